/// Unit tests of sph::Solver's memory: a scene pays only for what it composes (bytes per
/// particle per integrator, viscosity and transport; no tau storage without SPS).
#include <doctest/doctest.h>

#include <cstddef>
#include <vector>

#include "solver_test_support.hpp"

namespace {

using namespace sph_test;  // the shared solver scenes and helpers

template <class S, int D>
struct SmallTank {
  Numbers<S> n;
  sph::SolverParameters<S, D> par;
  sph::InitialParticles<S, D> init;
  SmallTank() {
    init = random_block<S, D>(n, D == 3 ? 4 : 8, S(0), S(0.1), S(0.1), S(0.001), 41);
    sph::Box<S, D> tank{Vec<S, D>::Zero(), Vec<S, D>::Constant(S(D == 3 ? 6 : 10) * n.dx)};
    init.boundary = sph::tank_walls(tank, n.dx, 2, false);
    par = parameters<S, D>(n, S(-0.05), S(0.15), S(9.81));
  }
};

template <class Sol, class Visc, class Transport = sph::NoXsph>
double bytes_after(int steps, const SmallTank<typename Sol::scalar_type, Sol::dimension>& sc,
                   Visc visc, Transport tr = {}) {
  Sol s(components<Sol>(sc.n, visc, sph::NoDensityTreatment{}, tr), sc.par, sc.init);
  for (int k = 0; k < steps; ++k) {
    const auto fail = s.step();
    REQUIRE(!fail);
  }
  REQUIRE(s.boundary_count() > 0);
  return s.bytes_per_particle();
}

template <class S, int D>
void memory_differences() {
  const SmallTank<S, D> sc;
  const auto art = artificial(sc.n);
  const double sz = sizeof(S);
  using Sym =
      SolverOf<S, D, sph::ArtificialViscosity<S>, sph::NoDensityTreatment, sph::Symplectic<S, D>>;
  using PC = SolverOf<S, D, sph::ArtificialViscosity<S>, sph::NoDensityTreatment,
                      sph::PredictorCorrector<S, D>>;
  using Ver =
      SolverOf<S, D, sph::ArtificialViscosity<S>, sph::NoDensityTreatment, sph::Verlet<S, D>>;
  // Before the first step no integrator holds history.
  CHECK(bytes_after<PC>(0, sc, art) == bytes_after<Sym>(0, sc, art));
  CHECK(bytes_after<Ver>(0, sc, art) == bytes_after<Sym>(0, sc, art));
  // After a step, every integrator array spans all particles (evolving() starts at 0 with
  // dynamic boundaries): Symplectic keeps v^n (D) and rho^n (1), Verlet v^{n-1} (D) and
  // rho^{n-1} (1), Predictor-Corrector x^n, v^n, rho^n (2D + 1). Per particle:
  const double sym1 = bytes_after<Sym>(1, sc, art);
  CHECK(sym1 - bytes_after<Sym>(0, sc, art) == doctest::Approx((D + 1) * sz).epsilon(1e-12));
  CHECK(bytes_after<Ver>(1, sc, art) == doctest::Approx(sym1).epsilon(1e-12));
  CHECK(bytes_after<PC>(1, sc, art) - sym1 == doctest::Approx(D * sz).epsilon(1e-12));
  // SPS adds the D (D + 1) / 2 components of tau over all particles, padded to 8 where the
  // fluid pass transposes the records (float, 3D, AVX-512); laminar alone adds none.
  using Lam = SolverOf<S, D, sph::LaminarViscosity<S>>;
  using Sps = SolverOf<S, D, sph::LaminarSpsViscosity<S>>;
  const double art0 = bytes_after<Sym>(0, sc, art);
  CHECK(bytes_after<Lam>(0, sc, laminar(sc.n)) == art0);
  CHECK(bytes_after<Sps>(0, sc, laminar_sps(sc.n)) - art0 ==
        doctest::Approx((sph::detail::transposes_stress<S, D> ? 8 : D * (D + 1) / 2) * sz)
            .epsilon(1e-12));
  // XSPH adds the D components of the drift velocity over all particles.
  using X = SolverOf<S, D, sph::ArtificialViscosity<S>, sph::NoDensityTreatment,
                     sph::Symplectic<S, D>, sph::Xsph<S>>;
  CHECK(bytes_after<X>(0, sc, art, sph::Xsph<S>(S(0.5))) - art0 ==
        doctest::Approx(D * sz).epsilon(1e-12));
}

/// Same size as LaminarSpsViscosity, but without the SPS closure: isolates the tau storage in
/// sizeof(Solver).
template <class S>
struct LaminarSameSize {
  using scalar_type = S;
  static constexpr bool has_pi = false;
  static constexpr bool has_lambda = true;
  static constexpr bool uses_sps = false;
  static constexpr const char* name = "laminar (padded)";
  sph::LaminarSpsViscosity<S> inner;
  S kinematic_viscosity() const { return inner.kinematic_viscosity(); }
  sph::ViscousTerms<S> terms(const sph::PairState<S>& p) const { return inner.terms(p); }
};

template <class S, int D, class Transport>
void sizeof_without_sps() {
  using WithSps = SolverOf<S, D, sph::LaminarSpsViscosity<S>, sph::NoDensityTreatment,
                           sph::Symplectic<S, D>, Transport>;
  using Without =
      SolverOf<S, D, LaminarSameSize<S>, sph::NoDensityTreatment, sph::Symplectic<S, D>, Transport>;
  static_assert(sizeof(LaminarSameSize<S>) == sizeof(sph::LaminarSpsViscosity<S>),
                "the stand-in viscosity must have the size of LaminarSpsViscosity");
  static_assert(!Without::uses_sps && WithSps::uses_sps, "only one composition uses SPS");
  // The tau records' vector is the whole difference. sizeof is a multiple of the alignment,
  // which is 16 where Eigen aligns a member (Vec<double, 2> in the parameters), so there the
  // difference is the vector rounded to it; were tau stored regardless, the difference would be 0.
  constexpr std::size_t tau_bytes = sizeof(std::vector<sph::detail::StressRecord<S, D>>);
  constexpr std::size_t align = alignof(Without);
  static_assert(alignof(WithSps) == align, "same alignment");
  const std::size_t diff = sizeof(WithSps) - sizeof(Without);
  INFO("sizeof difference " << diff << ", tau arrays " << tau_bytes << ", alignment " << align);
  if (align <= alignof(std::vector<S>)) {
    CHECK(diff == tau_bytes);
  } else {
    CHECK(diff + align > tau_bytes);
    CHECK(diff < tau_bytes + align);
  }
}

}  // namespace

TEST_CASE("solver memory: a scene pays only for what it composes") {
  SingleThread one;
  SUBCASE("2D double") { memory_differences<double, 2>(); }
  SUBCASE("3D double") { memory_differences<double, 3>(); }
  SUBCASE("3D float") { memory_differences<float, 3>(); }
  SUBCASE("sizeof: no tau storage without SPS") {
    sizeof_without_sps<double, 3, sph::Xsph<double>>();
    sizeof_without_sps<double, 2, sph::Xsph<double>>();
    sizeof_without_sps<float, 3, sph::Xsph<float>>();
    sizeof_without_sps<double, 3, sph::NoXsph>();
  }
}
