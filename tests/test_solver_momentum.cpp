/// Unit tests of sph::Solver: conservation of linear momentum without boundaries and gravity,
/// for every viscosity, XSPH and every integrator.
#include <doctest/doctest.h>

#include <cstddef>

#include "solver_test_support.hpp"

namespace {

using namespace sph_test;  // the shared solver scenes and helpers

template <class Sol>
Vec<double, Sol::dimension> total_momentum(const Sol& s) {
  Vec<double, Sol::dimension> p = Vec<double, Sol::dimension>::Zero();
  for (std::size_t i = s.boundary_count(); i < s.size(); ++i)
    p += double(s.particle_mass()) * s.velocity(i).template cast<double>();
  return p;
}

/// Total momentum change relative to sum m |v| over `steps` steps; sum m a relative to
/// sum m |a| right after evaluate_rates().
template <class Sol>
void check_momentum(Sol& s, int steps) {
  constexpr int D = Sol::dimension;
  REQUIRE(s.boundary_count() == 0);
  REQUIRE(s.fluid_count() > 50);
  s.evaluate_rates();
  Vec<double, D> force = Vec<double, D>::Zero();
  double force_scale = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const Vec<double, D> f = double(s.particle_mass()) * s.acceleration(i).template cast<double>();
    force += f;
    force_scale += f.norm();
  }
  // Each pair term is computed bit for bit antisymmetrically (r_ab, v_ab change sign, every
  // other factor is symmetric), so only the summation order differs: ~eps = 1e-16 per term and
  // ~50 terms per particle, at most ~1e-14 of sum m |term|, which here exceeds sum m |a| by
  // far less than the factor 100 that would bring it to 1e-12.
  INFO("sum m a = " << force.norm() << ", sum m |a| = " << force_scale);
  CHECK(force_scale > 0);
  CHECK(force.norm() <= 1e-12 * force_scale);

  double p_scale = 0;
  for (std::size_t i = 0; i < s.size(); ++i)
    p_scale += double(s.particle_mass()) * double(s.velocity(i).norm());
  const Vec<double, D> p0 = total_momentum(s);
  for (int k = 0; k < steps; ++k) {
    const auto fail = s.step();
    if (fail) FAIL("unexpected failure: " << fail->message());
  }
  // every stage changes sum m v by dt sum m a = 0 up to round-off ~ 1e-16 dt sum m |a|; over
  // 20 steps that is ~1e-14 of sum m |v|.
  const double change = (total_momentum(s) - p0).norm();
  INFO("momentum change " << change << " of scale " << p_scale);
  CHECK(change <= 1e-10 * p_scale);
  CHECK(s.counters().steps == steps);
}

template <int D, class Visc, class Transport, class MakeVisc>
void momentum_all_integrators(MakeVisc make_visc, Transport tr) {
  const Numbers<double> n;
  const int count = D == 2 ? 14 : 7;
  // |v| <= 1 m/s << c0 / 4, so that 2 dt |v| stays within the skin (0.1 h)
  const auto init = random_block<double, D>(n, count, 0.1, 0.2, 1.0, 0.01, 7u + unsigned(D));
  const auto par = parameters<double, D>(n, 0.0, 0.3);
  {
    using Sol = SolverOf<double, D, Visc, sph::NoDensityTreatment,
                         sph::PredictorCorrector<double, D>, Transport>;
    Sol s(components<Sol>(n, make_visc(n), sph::NoDensityTreatment{}, tr), par, init);
    INFO("predictor-corrector");
    check_momentum(s, 20);
  }
  {
    using Sol =
        SolverOf<double, D, Visc, sph::NoDensityTreatment, sph::Verlet<double, D>, Transport>;
    Sol s(components<Sol>(n, make_visc(n), sph::NoDensityTreatment{}, tr), par, init);
    INFO("verlet");
    check_momentum(s, 20);
  }
  {
    using Sol =
        SolverOf<double, D, Visc, sph::NoDensityTreatment, sph::Symplectic<double, D>, Transport>;
    Sol s(components<Sol>(n, make_visc(n), sph::NoDensityTreatment{}, tr), par, init);
    INFO("symplectic");
    check_momentum(s, 20);
  }
}

}  // namespace

TEST_CASE("solver: linear momentum is conserved without boundaries and gravity") {
  SingleThread one;
  auto art = [](const Numbers<double>& n) { return artificial(n); };
  auto lam = [](const Numbers<double>& n) { return laminar(n); };
  auto sps = [](const Numbers<double>& n) { return laminar_sps(n); };
  SUBCASE("2D artificial") {
    momentum_all_integrators<2, sph::ArtificialViscosity<double>>(art, sph::NoXsph{});
  }
  SUBCASE("3D artificial") {
    momentum_all_integrators<3, sph::ArtificialViscosity<double>>(art, sph::NoXsph{});
  }
  SUBCASE("2D laminar") {
    momentum_all_integrators<2, sph::LaminarViscosity<double>>(lam, sph::NoXsph{});
  }
  SUBCASE("3D laminar") {
    momentum_all_integrators<3, sph::LaminarViscosity<double>>(lam, sph::NoXsph{});
  }
  SUBCASE("2D laminar + SPS") {
    momentum_all_integrators<2, sph::LaminarSpsViscosity<double>>(sps, sph::NoXsph{});
  }
  SUBCASE("3D laminar + SPS") {
    momentum_all_integrators<3, sph::LaminarSpsViscosity<double>>(sps, sph::NoXsph{});
  }
  SUBCASE("2D artificial + XSPH") {
    momentum_all_integrators<2, sph::ArtificialViscosity<double>>(art, sph::Xsph<double>(0.5));
  }
  SUBCASE("3D artificial + XSPH") {
    momentum_all_integrators<3, sph::ArtificialViscosity<double>>(art, sph::Xsph<double>(0.5));
  }
}
