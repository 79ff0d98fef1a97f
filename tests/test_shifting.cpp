/// Particle shifting (FickianShifting, the shifting pass): the law's pointwise terms, a
/// perturbed lattice that relaxes, a free surface that shifting leaves where it is, and the
/// fluid pass's shift sums against brute force, taken from the last rate evaluation of a step.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <sph/sph.hpp>
#include <utility>
#include <vector>

#include "solver_test_support.hpp"

namespace {

using S = double;
constexpr int D = 2;
using V2 = sph::Vec<S, D>;
using sph_test::check_invalid;
using sph_test::Numbers;

template <class Shifting>
auto make_solver(const Numbers<S>& n, const sph::SolverParameters<S, D>& par,
                 const sph::InitialParticles<S, D>& init, Shifting shifting) {
  return sph_test::artificial_solver_with<S, D>(n, par, init, shifting);
}

sph::FickianShifting<S, D> fickian(const Numbers<S>& n, S threshold = -1) {
  return sph::FickianShifting<S, D>({.h = n.h, .coefficient = 2, .surface_threshold = threshold});
}

/// Spread of the nearest-neighbour distances of the fluid, (max - min) / dx over the particles
/// (brute force, periodic along the axes of the given periods; 0: not periodic): 0 for a
/// perfect lattice.
template <class Sol>
S nearest_spread(const Sol& s, S dx, V2 period) {
  const auto [fb, fe] = s.fluid_range();
  S lo = 1e30, hi = 0;
  for (std::size_t i = fb; i < fe; ++i) {
    S best = 1e30;
    for (std::size_t j = fb; j < fe; ++j) {
      if (j == i) continue;
      V2 r = s.position(i) - s.position(j);
      for (int d = 0; d < D; ++d) {
        if (period[d] > 0) r[d] -= period[d] * std::round(r[d] / period[d]);
      }
      best = std::min(best, r.norm());
    }
    lo = std::min(lo, best);
    hi = std::max(hi, best);
  }
  return (hi - lo) / dx;
}

}  // namespace

TEST_CASE("FickianShifting: equation terms, surface factor and parameter ranges") {
  const Numbers<S> n;
  const auto law = fickian(n);
  CHECK(law.surface_threshold() == doctest::Approx(1.5));
  CHECK(sph::FickianShifting<S, 3>({.h = n.h}).surface_threshold() == doctest::Approx(2.75));
  // f = clamp((div r - 1.5) / (2 - 1.5), 0, 1)
  CHECK(law.surface_factor(1.0) == 0);
  CHECK(law.surface_factor(1.75) == doctest::Approx(0.5));
  CHECK(law.surface_factor(2.1) == 1);
  // dr = -f A h |v| dt grad C, in the bulk (f = 1)
  sph::ShiftSums<S, D> sums;
  sums.grad_c = V2(30, -40);
  sums.div_r = 2;
  const V2 dr = law.displacement(sums, 1.5, 1e-4);
  CHECK(dr[0] == doctest::Approx(-2 * n.h * 1.5 * 1e-4 * 30));
  CHECK(dr[1] == doctest::Approx(2 * n.h * 1.5 * 1e-4 * 40));
  sums.div_r = 1.4;  // at the surface: not shifted
  CHECK(law.displacement(sums, 1.5, 1e-4).norm() == 0);

  using F = sph::FickianShifting<S, D>;
  check_invalid([&] { F({.h = 0}); }, {"shifting h", "> 0"});
  check_invalid([&] { F({.h = n.h, .coefficient = 7}); }, {"shifting coefficient A"});
  check_invalid([&] { F({.h = n.h, .surface_threshold = 2}); },
                {"shifting surface_threshold", "(0, 2)"});
}

TEST_CASE("shifting: a solver refuses a shifting law built with another h") {
  const Numbers<S> n;
  auto init = sph_test::random_block<S, D>(n, 6, 0.1, 0.1, 0, 0, 1);
  const auto par = sph_test::parameters<S, D>(n, 0, 0.3);
  Numbers<S> other = n;
  other.h = 1.5 * n.dx;
  check_invalid([&] { make_solver(n, par, init, fickian(other)); },
                {"shifting h", "must equal the solver's h"});
}

// A periodic block moving at 1 m/s with every particle moved by up to 0.25 dx: shifting
// diffuses the particles down their concentration gradient, so the lattice evens out; without
// it only the pressure acts. Both runs are the same but for the shifting law.
TEST_CASE("shifting: a perturbed periodic lattice in uniform motion relaxes") {
  const Numbers<S> n;
  const int count = 24;
  const S L = count * n.dx;
  auto init = sph_test::random_block<S, D>(n, count, 0, 0.25, 0, 0, 7);
  init.fluid_velocity.assign(init.fluid.size(), V2(1, 0));
  init.fluid_density.clear();
  const auto par = sph_test::periodic_parameters<S, D>(n, count);
  const V2 period(L, L);
  auto shifted = make_solver(n, par, init, fickian(n));
  auto plain = make_solver(n, par, init, sph::NoShifting{});
  const S before = nearest_spread(shifted, n.dx, period);
  const long steps = 400;
  REQUIRE_FALSE(shifted.run_until(1e9, steps, [](auto&) {}));
  REQUIRE_FALSE(plain.run_until(1e9, steps, [](auto&) {}));
  const S with = nearest_spread(shifted, n.dx, period);
  const S without = nearest_spread(plain, n.dx, period);
  MESSAGE("nearest-neighbour spread / dx: start "
          << before << ", after " << steps << " steps with shifting " << with << ", without "
          << without << "; sorts " << shifted.counters().skin_sorts);
  CHECK(with < 0.5 * before);
  CHECK(with < 0.5 * without);
}

// A slab of fluid at rest density, periodic along x, free above and below, moving at 1 m/s
// along x without gravity: no force acts, so only shifting can move particles across the
// flow. With the free-surface correction the surfaces stay where they are; with a threshold so
// low that the surface particles count as bulk, shifting pushes them out along the normal.
TEST_CASE("shifting: surface particles are not moved along the normal") {
  const Numbers<S> n;
  const int columns = 24, rows = 12;
  const S L = columns * n.dx;
  sph::InitialParticles<S, D> init;
  init.fluid = sph::fill_box(sph::Box<S, D>{{0, 0.1}, {L, 0.1 + rows * n.dx}}, n.dx);
  init.fluid_velocity.assign(init.fluid.size(), V2(1, 0));
  auto par = sph_test::parameters<S, D>(n, 0, L);
  par.domain.hi[1] = 0.4;
  par.domain.periodic = {true, false};
  auto extent = [](const auto& s) {
    const auto [fb, fe] = s.fluid_range();
    S lo = 1e30, hi = -1e30;
    for (std::size_t i = fb; i < fe; ++i) {
      lo = std::min(lo, s.position(i)[1]);
      hi = std::max(hi, s.position(i)[1]);
    }
    return std::pair{lo, hi};
  };
  auto corrected = make_solver(n, par, init, fickian(n));
  auto uncorrected = make_solver(n, par, init, fickian(n, 1e-3));
  const auto [lo0, hi0] = extent(corrected);
  const long steps = 300;
  REQUIRE_FALSE(corrected.run_until(1e9, steps, [](auto&) {}));
  REQUIRE_FALSE(uncorrected.run_until(1e9, steps, [](auto&) {}));
  const auto [lo1, hi1] = extent(corrected);
  const auto [lo2, hi2] = extent(uncorrected);
  MESSAGE("slab surfaces after " << steps << " steps, in dx: corrected " << (lo1 - lo0) / n.dx
                                 << " / " << (hi1 - hi0) / n.dx << ", uncorrected "
                                 << (lo2 - lo0) / n.dx << " / " << (hi2 - hi0) / n.dx);
  // The surfaces stay within 1 % of dx; without the correction they move out by more.
  CHECK(std::abs(lo1 - lo0) < 0.01 * n.dx);
  CHECK(std::abs(hi1 - hi0) < 0.01 * n.dx);
  CHECK(hi2 - hi0 > 0.05 * n.dx);
  CHECK(lo0 - lo2 > 0.05 * n.dx);
}

namespace {

/// A shifting law that exposes its sums: the displacement is (grad_c, div_r) scaled by 1e-7 m^2
/// (1e-7 m for div_r), whatever the speed and step, so that a particle's shift is a readout of
/// the sums the fluid pass gave it.
struct SumsReadout {
  using scalar_type = double;
  static constexpr int dimension = 3;
  static constexpr bool enabled = true;
  static constexpr const char* name = "sums readout";
  double h_;
  double h() const { return h_; }
  sph::Vec<double, 3> displacement(const sph::ShiftSums<double, 3>& sums, double, double) const {
    return 1e-7 * sph::Vec<double, 3>(sums.grad_c[0], sums.grad_c[1], sums.grad_c[2] + sums.div_r);
  }
};

template <class Shifting, class Integrator = sph::Verlet<S, 3>>
using Solver3 = sph::Solver<S, 3, sph::WendlandC2<S, 3>, sph::Tait<S>, sph::ArtificialViscosity<S>,
                            sph::NoDensityTreatment, Integrator, sph::DynamicBoundary<S>,
                            sph::NoXsph, Shifting>;

/// An integrator with two rate evaluations that leaves the state as it found it: the first
/// evaluation with every moving particle displaced by `offset` times a smooth field of its
/// position, the last with the positions restored. A shift must take the sums of the last.
struct TwoLooks {
  static constexpr int evaluations_per_step = 2;
  S offset = 0;
  template <class Sys>
  S step(Sys& sys) {
    const auto [b, e] = sys.moving();
    std::vector<S> saved[3];
    for (int d = 0; d < 3; ++d) saved[d].assign(sys.x(d) + b, sys.x(d) + e);
    for (std::size_t i = b; i < e; ++i) {
      const S phase = 40 * (sys.x(0)[i] + 2 * sys.x(1)[i] + 3 * sys.x(2)[i]);
      for (int d = 0; d < 3; ++d) sys.x(d)[i] += offset * std::sin(phase + d);
    }
    sys.evaluate_rates();
    for (int d = 0; d < 3; ++d) std::copy(saved[d].begin(), saved[d].end(), sys.x(d) + b);
    sys.evaluate_rates();
    return sys.time_step();  // a dt for the monitor: nothing was advanced by it
  }
  void reorder(std::span<const std::uint32_t>) {}
  std::size_t storage_bytes() const { return 0; }
};

/// The block of the brute-force test below: 8^3 fluid particles moved by up to 0.3 dx,
/// densities within 2 % of rho0, on three wall layers.
sph::InitialParticles<S, 3> sums_block(const Numbers<S>& n) {
  auto init = sph_test::random_block<S, 3>(n, 8, 0.1, 0.3, 0.5, 0.02, 11);
  init.boundary =
      sph::fill_box(sph::Box<S, 3>{{0.06, 0.06, 0.1 - 3 * n.dx}, {0.22, 0.22, 0.1}}, n.dx);
  return init;
}

template <class Solver, class Shifting, class Integrator>
typename Solver::ComponentsType sums_components(const Numbers<S>& n, Shifting shifting,
                                                Integrator integrator) {
  return {sph::WendlandC2<S, 3>(n.h),
          sph::Tait<S>(1000, n.c0),
          sph_test::artificial(n),
          {},
          integrator,
          sph::DynamicBoundary<S>(1000),
          {},
          shifting};
}

/// Steps a solver with the SumsReadout law and one without shifting once from sums_block with
/// integrator, and checks each fluid particle's shift (the difference of the two) against the
/// SumsReadout shift of the brute-force sums over every particle within 2h at the block's
/// initial positions and densities: within 1e-9 of the largest, which must be above 1e-6 m.
template <class Integrator>
void check_shift_readout(const Integrator& integrator) {
  using V3 = sph::Vec<S, 3>;
  using Shifted = Solver3<SumsReadout, Integrator>;
  using Plain = Solver3<sph::NoShifting, Integrator>;
  const Numbers<S> n;
  const auto init = sums_block(n);
  auto par = sph_test::parameters<S, 3>(n, 0, 0.4);
  par.monitor.density_band = 0.5;
  Shifted shifted(sums_components<Shifted>(n, SumsReadout{n.h}, integrator), par, init);
  Plain plain(sums_components<Plain>(n, sph::NoShifting{}, integrator), par, init);
  REQUIRE(!shifted.step());
  REQUIRE(!plain.step());
  REQUIRE(shifted.counters().skin_sorts == 0);
  REQUIRE(shifted.counters().evaluations == Integrator::evaluations_per_step);

  const std::size_t nb = init.boundary.size();
  std::vector<V3> x0(init.boundary.begin(), init.boundary.end());
  x0.insert(x0.end(), init.fluid.begin(), init.fluid.end());
  std::vector<S> rho0(nb, 1000);
  rho0.insert(rho0.end(), init.fluid_density.begin(), init.fluid_density.end());
  const sph::WendlandC2<S, 3> kernel(n.h);
  const S R = kernel.support_radius(), mass = shifted.particle_mass();
  double worst = 0, largest = 0;
  const auto [fb, fe] = shifted.fluid_range();
  for (std::size_t i = fb; i < fe; ++i) {
    REQUIRE(shifted.id(i) == plain.id(i));
    const std::size_t a = shifted.id(i);
    V3 grad = V3::Zero();
    S div = 0;
    for (std::size_t b = 0; b < x0.size(); ++b) {
      const V3 r = x0[a] - x0[b];
      const S d = r.norm();
      if (b == a || d >= R) continue;
      const S fv = kernel.grad_factor(d) * mass / rho0[b];
      grad += fv * r;
      div -= fv * d * d;
    }
    const V3 expected = 1e-7 * V3(grad[0], grad[1], grad[2] + div);
    const V3 got = shifted.position(i) - plain.position(i);
    worst = std::max(worst, (got - expected).norm());
    largest = std::max(largest, expected.norm());
  }
  MESSAGE("largest expected shift " << largest << " m, largest difference " << worst << " m");
  CHECK(largest > 1e-6);
  CHECK(worst <= 1e-9 * largest);
}

}  // namespace

// The shifting sums come from the last rate evaluation of a step, Verlet's only one, at the
// positions and densities the step started from: each fluid particle's sums, read back through
// its shift, against a brute-force sum over every particle (fluid and wall) within 2h. A 3D
// block with every particle moved by up to 0.3 dx, densities within 2 % of rho0, on three wall
// layers, so that surfaces, corners and walls all contribute.
TEST_CASE("shifting: the fluid pass's shift sums match brute force pair by pair (3D)") {
  check_shift_readout(sph::Verlet<S, 3>());
}

// With two rate evaluations in a step (as the symplectic and predictor-corrector integrators
// have), the shift takes the sums of the last: TwoLooks evaluates first at displaced positions,
// last at the initial ones, so the shift must read the brute-force sums there; the sums of the
// first evaluation, or none, would not.
TEST_CASE("shifting: with two rate evaluations a step shifts by the sums of the last") {
  check_shift_readout(TwoLooks{.offset = S(0.2 * Numbers<S>{}.dx)});
}
