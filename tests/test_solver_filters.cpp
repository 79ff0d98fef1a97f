/// Unit tests of sph::Solver's density filters: Shepard and MLS on irregular clouds and across
/// a periodic boundary.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <random>
#include <vector>

#include "solver_test_support.hpp"

namespace {

using namespace sph_test;  // the shared solver scenes and helpers

/// An irregular cloud: a count^D lattice at spacing dx, every particle moved by up to 0.35 dx
/// per axis (no boundary particles, whose density is rho0, not the field).
template <class S, int D>
std::vector<Vec<S, D>> cloud(S dx, int count, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  sph::Box<S, D> box{Vec<S, D>::Zero(), Vec<S, D>::Constant(S(count) * dx)};
  auto pts = sph::fill_box(box, dx);
  for (auto& p : pts) {
    for (int d = 0; d < D; ++d) p[d] += S(0.35 * dx * u(rng));
  }
  return pts;
}

/// Solver over the cloud with density field(x), filter F, to call reinitialise_density() on.
template <int D, class F, class Field>
auto filter_solver(double dx, int count, F filter, Field field) {
  using S = double;
  using Sol = SolverOf<S, D, sph::ArtificialViscosity<S>, F>;
  Numbers<S> n;
  n.dx = dx;
  n.h = 1.3 * dx;
  sph::InitialParticles<S, D> init;
  init.fluid = cloud<S, D>(dx, count, 31u + unsigned(D));
  for (const auto& p : init.fluid) init.fluid_density.push_back(field(p));
  const auto par = parameters<S, D>(n, -dx, (count + 1) * dx);
  return Sol(components<Sol>(n, artificial(n), filter), par, init);
}

template <int D>
void shepard_constant(double dx, int count) {
  const double c = 1003.7;  // a constant field other than rho0 (the mass is rho0 dx^D)
  auto s =
      filter_solver<D>(dx, count, sph::ShepardFilter(), [&](const Vec<double, D>&) { return c; });
  s.reinitialise_density();
  CHECK(s.counters().filter_applications == 1);
  // rho_a = sum m W / sum (m / c) W = c exactly; round-off ~ (number of neighbours) eps
  double worst = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    worst = std::max(worst, std::abs(s.density(i) / c - 1));
  INFO("worst relative deviation " << worst);
  CHECK(worst < 1e-13);
}

/// MLS on the linear field rho = 1000 (1 + 0.1 x/L + 0.2 y/L (+ 0.15 z/L)), L the cloud size:
/// rho_a = beta . b with b = A [rho_a, -grad rho] (since m_b = rho_b V_b), so beta . b = rho_a
/// exactly for any positions; round-off: cond(A) eps ~ 1e-12 at most. Particles whose kernel
/// support lies inside the cloud (2h from every face) have a well-conditioned A and must not
/// fall back to Shepard.
template <int D>
void mls_linear(double dx, int count) {
  const double L = count * dx;
  auto field = [&](const Vec<double, D>& p) {
    double r = 1 + 0.1 * p[0] / L + 0.2 * p[1] / L;
    if constexpr (D == 3) r += 0.15 * p[2] / L;
    return rho0 * r;
  };
  auto s = filter_solver<D>(dx, count, sph::MlsFilter(), field);
  s.reinitialise_density();
  const double h = 1.3 * dx;
  long mismatched = 0, interior = 0, interior_mismatched = 0;
  double worst_matched = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto p = s.position(i);
    const bool inside = p.minCoeff() > 2 * h && p.maxCoeff() < L - 2 * h;
    interior += inside;
    const double err = std::abs(s.density(i) / field(p) - 1);
    if (err > 1e-10) {
      ++mismatched;
      interior_mismatched += inside;
    } else {
      worst_matched = std::max(worst_matched, err);
    }
  }
  INFO("dx = " << dx << ": " << s.size() << " particles, " << interior << " interior, "
               << s.counters().mls_fallbacks << " fallbacks, " << mismatched << " not reproduced ("
               << interior_mismatched << " interior)");
  REQUIRE(interior > 0);
  CHECK(s.counters().mls_fallbacks < long(s.size()) - interior + 1);  // at most the edge particles
  // every particle that did not fall back reproduces the field
  CHECK(mismatched <= s.counters().mls_fallbacks);
  CHECK(interior_mismatched == 0);
  CHECK(worst_matched < 1e-10);
}

}  // namespace

TEST_CASE("solver filters: Shepard reproduces a constant density on an irregular cloud") {
  SingleThread one;
  shepard_constant<2>(0.01, 16);
  shepard_constant<3>(0.01, 8);
}

TEST_CASE("solver filters: MLS reproduces a linear density field (dx = 1 m)") {
  SingleThread one;
  mls_linear<2>(1.0, 16);
  mls_linear<3>(1.0, 9);
}

TEST_CASE("solver filters: MLS does not fall back in the interior at dx = 1 cm") {
  SingleThread one;
  // The same cloud at the spacing of the seed paper's dam break. MLS reproduces a linear field
  // for any length unit; the fallback criterion must not depend on it either.
  mls_linear<2>(0.01, 16);
  mls_linear<3>(0.01, 9);
}

TEST_CASE("solver filters: MLS on a step where particles wrap a periodic boundary") {
  // A fully periodic 12 x 12 lattice (dx = 1 m, so that the unit-dependent fallback above does
  // not interfere) moving uniformly at u = 1 m/s along x: v_ab = 0 and p = 0, so nothing but the
  // positions changes, and every particle has its full neighbourhood at all times. MLS every
  // step must therefore never fall back. dt = 0.2 h / c0 = 0.013 s, so the column at
  // x = 11.5 m wraps to x = 0 during step 39; the filter runs right after wrap_periodic() on
  // that step.
  SingleThread one;
  using S = double;
  constexpr int D = 2;
  using Sol = SolverOf<S, D, sph::ArtificialViscosity<S>, sph::MlsFilter>;
  Numbers<S> n;
  n.dx = 1.0;
  n.h = 1.3;
  sph::InitialParticles<S, D> init;
  init.fluid = sph::fill_box(sph::Box<S, D>{{0, 0}, {12, 12}}, n.dx);
  init.fluid_velocity.assign(init.fluid.size(), Vec<S, D>(1.0, 0.0));
  auto par = parameters<S, D>(n, 0.0, 12.0);
  par.domain.periodic = {true, true};
  Sol s(components<Sol>(n, artificial(n), sph::MlsFilter(1)), par, init);
  bool wrapped = false;
  for (int k = 0; k < 45; ++k) {
    const auto fail = s.step();
    REQUIRE(!fail);
    for (std::size_t i = 0; i < s.size(); ++i) wrapped = wrapped || s.position(i)[0] < 0.4;
  }
  REQUIRE(wrapped);  // the scene did exercise the wrap
  CHECK(s.counters().filter_applications == 45);
  double worst = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    worst = std::max(worst, std::abs(s.density(i) / rho0 - 1));
  CHECK(worst < 1e-12);
  INFO("a wrapped particle is still binned in its old cell at the far side when the filter runs");
  CHECK(s.counters().mls_fallbacks == 0);
}
