/// Probes (include/sph/probe/): Shepard interpolation and the kernel sum on a lattice, the
/// water height at a gauge in still water, the pressure at a wall sensor (at a point and
/// averaged over its face).
#include <doctest/doctest.h>

#include <cmath>
#include <optional>
#include <sph/sph.hpp>
#include <string>
#include <type_traits>

namespace {

using S = double;
constexpr int D = 2;
using V = sph::Vec<S, D>;
using Kernel = sph::WendlandC2<S, D>;
using Sol = sph::Solver<S, D, Kernel, sph::Tait<S>, sph::ArtificialViscosity<S>,
                        sph::NoDensityTreatment, sph::Symplectic<S, D>, sph::DynamicBoundary<S>>;

constexpr S rho0 = 1000, g = 9.81, dx = 0.01, h = 1.3 * dx;

/// A solver (not stepped) over init, in a domain 0.2 m beyond [0, 1]^2.
Sol make_solver(const sph::InitialParticles<S, D>& init, S c0) {
  sph::SolverParameters<S, D> par;
  par.dx = dx;
  par.h = h;
  par.rho0 = rho0;
  par.c0 = c0;
  par.gravity = V(0, -g);
  par.domain.lo = V(-0.2, -0.2);
  par.domain.hi = V(1.2, 1.2);
  const sph::Tait<S> eos(rho0, c0);
  return Sol({Kernel(h),
              eos,
              sph::ArtificialViscosity<S>({.alpha = 0.1, .h = h, .c0 = c0}),
              {},
              {},
              sph::DynamicBoundary<S>(rho0)},
             par, init);
}

/// Still water H deep filling [0, width] of a tank [0, tank_width] (open top, 3 wall layers),
/// at its hydrostatic density; walls under and beside the water wet.
Sol still_water(S width, S tank_width, S H) {
  const S c0 = 10 * std::sqrt(g * H);
  const sph::Tait<S> eos(rho0, c0);
  sph::InitialParticles<S, D> init;
  init.fluid = sph::fill_box(sph::Box<S, D>{V(0, 0), V(width, H)}, dx);
  init.boundary = sph::tank_walls(sph::Box<S, D>{V(0, 0), V(tank_width, 0.5)}, dx, 3, true);
  sph::set_hydrostatic_densities(init, eos, g, H, [&](const V& p) { return p[0] < width; });
  return make_solver(init, c0);
}

}  // namespace

TEST_CASE("probe: Shepard interpolation reproduces constant and linear fields inside a lattice") {
  sph::InitialParticles<S, D> init;
  init.fluid = sph::fill_box(sph::Box<S, D>{V(0, 0), V(0.3, 0.3)}, dx);
  const Sol s = make_solver(init, 20);
  auto linear = [](const V& x) { return 1 + 2 * x[0] - 3 * x[1]; };
  auto field = [&](std::size_t j) { return linear(s.position(j)); };
  for (const sph::Vec<double, D>& x :
       {sph::Vec<double, D>(0.15, 0.15), sph::Vec<double, D>(0.1234, 0.0871),
        sph::Vec<double, D>(0.05, 0.2477)}) {
    // The kernel sum of a lattice: 1 to within 0.5 % (Wendland C2, h = 1.3 dx).
    CHECK(sph::fluid_fraction(s, x) == doctest::Approx(1).epsilon(5e-3));
    const auto one = sph::shepard_interpolation(
        s, x, [](std::size_t) { return 1.0; }, 0.5);
    REQUIRE(one);
    CHECK(*one == doctest::Approx(1).epsilon(1e-14));
    // A linear field: exact up to the kernel sum's first moment, here below 1 % of |grad f| dx.
    const auto f = sph::shepard_interpolation(s, x, field, 0.5);
    REQUIRE(f);
    CHECK(std::abs(*f - linear(x)) < 1e-2 * std::sqrt(13.0) * dx);
  }
  // Outside the water: no fluid in reach, no value.
  const sph::Vec<double, D> dry(0.6, 0.6);
  CHECK(sph::fluid_fraction(s, dry) == 0);
  CHECK_FALSE(sph::shepard_interpolation(s, dry, field, 0.1));
  CHECK_THROWS_AS(sph::shepard_interpolation(s, dry, field, 2.0), sph::invalid_argument);
  CHECK_THROWS_AS(sph::fluid_fraction(s, sph::Vec<double, D>(NAN, 0.1)), sph::invalid_argument);
}

TEST_CASE("probe: a gauge in still water reads its depth, on a dry floor 0") {
  const S H = 0.3;
  const Sol s = still_water(0.4, 0.8, H);
  // The depth the particles stand for: the column's volume per unit width, each particle
  // m / rho_b = dx^2 rho0 / rho_b (a little less than dx^2 under pressure).
  const sph::Tait<S> eos(rho0, 10 * std::sqrt(g * H));
  double volume_depth = 0;
  for (int k = 0; k < 30; ++k) {
    volume_depth += dx * rho0 / sph::hydrostatic_density(eos, g, H, (k + 0.5) * dx);
  }
  CHECK(volume_depth < H);
  const double wet = sph::water_height(s, sph::Vec<double, D>(0.2, 0.0), 0.5);
  CHECK(wet == doctest::Approx(volume_depth).epsilon(1e-3));
  CHECK(std::abs(wet - H) < dx / 2);
  CHECK(sph::water_height(s, sph::Vec<double, D>(0.7, 0.0), 0.5) == 0);
  CHECK_THROWS_AS(sph::water_height(s, sph::Vec<double, D>(0.2, 0.0), -0.1), sph::invalid_argument);
}

TEST_CASE("probe: a floor sensor under still water reads the hydrostatic pressure") {
  const S H = 0.3;
  const Sol s = still_water(0.4, 0.8, H);
  const sph::Vec<double, D> up(0, 1);
  // Read 1.5 smoothing lengths above the floor (the default): rho0 g (H - 1.5 h), within 1 %.
  const double p = sph::wall_pressure(s, sph::Vec<double, D>(0.2, 0.0), up);
  CHECK(p == doctest::Approx(rho0 * g * (H - 1.5 * h)).epsilon(0.01));
  // One smoothing length above it, rho0 g (H - h), within 1 % too (the kernel support there is
  // cut by the floor, which tilts the Shepard weights upwards).
  const double p1 = sph::wall_pressure(s, sph::Vec<double, D>(0.2, 0.0), up, {.offset_h = 1});
  CHECK(p1 == doctest::Approx(rho0 * g * (H - h)).epsilon(0.01));
  CHECK(sph::wall_pressure(s, sph::Vec<double, D>(0.7, 0.0), up) == 0);  // dry floor
  // At the free surface the kernel sum is about 0.5: above it a reading is refused as dry.
  CHECK(sph::wall_pressure(s, sph::Vec<double, D>(0.2, H + 0.5 * h), up, {.offset_h = 0}) == 0);
  CHECK_THROWS_AS(sph::wall_pressure(s, sph::Vec<double, D>(0.2, 0.0), sph::Vec<double, D>(0, 2)),
                  sph::invalid_argument);
  CHECK_THROWS_AS(sph::wall_pressure(s, sph::Vec<double, D>(0.2, 0.0), up, {.offset_h = 4}),
                  sph::invalid_argument);
  CHECK_THROWS_WITH_AS(
      sph::wall_pressure(s, sph::Vec<double, D>(0.2, 0.0), up, {.min_kernel_sum = 2}),
      "sph: min_kernel_sum = 2: must be in [0, 1]", sph::invalid_argument);
}

TEST_CASE("probe: a sensor's face, its points and their shares") {
  for (const double d : {0.009, 0.05, 0.2}) {
    const auto check = [&](const auto& points, const auto& n, double second_moment,
                           double tolerance) {
      double total = 0, r2 = 0;
      std::decay_t<decltype(n)> first = std::decay_t<decltype(n)>::Zero();
      for (const auto& p : points) {
        CHECK(p.weight > 0);
        CHECK(std::abs(p.offset.dot(n)) < 1e-15);       // in the face's plane
        CHECK(p.offset.norm() <= d / 2 * (1 + 1e-12));  // on the face
        total += p.weight;
        first += p.weight * p.offset;
        r2 += p.weight * p.offset.squaredNorm();
      }
      CHECK(total == doctest::Approx(1).epsilon(1e-12));
      CHECK(first.norm() < 1e-15);  // a linear field averages to its value at the centre
      if (second_moment > 0) CHECK(r2 == doctest::Approx(second_moment).epsilon(tolerance));
    };
    const sph::Vec<double, 2> n2 = sph::Vec<double, 2>(0.6, 0.8);
    check(sph::detail::face_points<2>(n2, d, h), n2, 0, 0);
    // A disc's mean of r^2 is (d/2)^2 / 2; the points have it to 1 / (16 R^4), R >= 2.
    for (const sph::Vec<double, 3>& n3 :
         {sph::Vec<double, 3>(1, 0, 0), sph::Vec<double, 3>(0, 0, 1),
          sph::Vec<double, 3>(sph::Vec<double, 3>(1, 2, 2) / 3)}) {
      const int rings = std::max(2, int(std::ceil(d / h)));
      const auto points = sph::detail::face_points<3>(n3, d, h);
      CHECK(points.size() == std::size_t(1 + 3 * rings * (rings + 1)));
      check(points, n3, d * d / 8, 1.0 / (16.0 * std::pow(rings, 4)));
    }
  }
}

TEST_CASE("probe: a sensor with a face reads the area mean of the pressure over it") {
  const S H = 0.3;
  const Sol s = still_water(0.4, 0.8, H);
  const sph::Vec<double, D> right(1, 0);
  const double d = 0.1;
  // On the side wall x = 0, a face wholly under water: the hydrostatic pressure is linear over
  // it, so its mean is the pressure at the centre, rho0 g (H - z), within 1 %.
  const sph::Vec<double, D> mid(0, H / 2);
  const double face = sph::wall_pressure(s, mid, right, {.face_diameter = d});
  CHECK(face == doctest::Approx(rho0 * g * H / 2).epsilon(0.01));
  CHECK(face == doctest::Approx(sph::wall_pressure(s, mid, right)).epsilon(2e-3));
  // A face centred on the free surface, half wet: the mean over it of rho0 g (H - z) where wet
  // and 0 where dry is rho0 g d / 8, within 5 % (the Shepard pressure in the last smoothing
  // length under the surface is hydrostatic to a few per cent); the point at its centre is dry.
  // Averaging over the wet points alone would read twice that.
  const sph::Vec<double, D> surface(0, H);
  const double half_wet = sph::wall_pressure(s, surface, right, {.face_diameter = d});
  CHECK(half_wet == doctest::Approx(rho0 * g * d / 8).epsilon(0.05));
  CHECK(sph::wall_pressure(s, surface, right) == 0);
  CHECK_THROWS_WITH_AS(sph::wall_pressure(s, mid, right, {.face_diameter = -0.01}),
                       "sph: sensor face_diameter = -0.01: must be in [0, 1]",
                       sph::invalid_argument);
}
