/// Unit tests of sph::Solver: the fast particle loops against a brute-force evaluation of the
/// seed paper's equations (Eqs. 6, 8-10, 12, 13, XSPH and delta-SPH as the components document
/// them), pair by pair.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <string>
#include <type_traits>
#include <vector>

#include "solver_test_support.hpp"

namespace {

using namespace sph_test;  // the shared solver scenes and helpers

/// What the reference evaluation includes.
struct Terms {
  double alpha = 0;        ///< artificial viscosity (Eq. 10) when > 0
  double nu = 0;           ///< laminar viscosity (Eq. 12) when > 0
  bool sps = false;        ///< SPS stress (Eq. 13), Cs = 0.12, CI = 0.0066, dl = dx
  double xsph = 0;         ///< XSPH epsilon when > 0
  double delta = 0;        ///< delta-SPH coefficient when > 0
  bool tensile = false;    ///< Monaghan's (2000) tensile correction, epsilon 0.2 / 0.01, n = 4
  double wall_factor = 1;  ///< multiplies the artificial viscosity of fluid-boundary pairs
};

template <int D>
struct Reference {
  std::vector<Vec<double, D>> a, drift;
  std::vector<double> drho;
  std::vector<double> a_scale, drho_scale, drift_scale;  ///< sums of |term|: the round-off scale
  double mu_max = 0;  ///< max |h v_ab . r_ab / (r_ab^2 + eta^2)| over fluid particles' pairs
};

/// Eqs. 6, 8-10, 12, 13 of the seed paper, with what the solver documents: eta^2 = 0.01 h^2 in
/// mu_ab and in Eq. 12, c_ab = c0, rho_ab = (rho_a + rho_b) / 2; boundary particles have v = 0,
/// carry no SPS stress, get p from the equation of state at max(rho, rho0) (DynamicBoundary's
/// clamp; that density is also the rho_b of p_b / rho_b^2) and d rho/dt from their fluid
/// neighbours; XSPH and delta-SPH sum over fluid neighbours only.
template <class Sol>
Reference<Sol::dimension> reference(const Sol& s, const Terms& t, const Numbers<double>& n,
                                    double g) {
  constexpr int D = Sol::dimension;
  using V = Vec<double, D>;
  using M = sph::Mat<double, D>;
  const std::size_t N = s.size(), nb = s.boundary_count();
  const sph::WendlandC2<double, D> kernel(n.h);
  const sph::Tait<double> eos(rho0, n.c0);
  const double m = double(s.particle_mass()), h = n.h, eta2 = 0.01 * h * h, c0 = n.c0;
  std::vector<V> x(N), v(N);
  std::vector<double> rho(N), prho2(N);
  for (std::size_t i = 0; i < N; ++i) {
    x[i] = s.position(i).template cast<double>();
    v[i] = s.velocity(i).template cast<double>();
    rho[i] = double(s.density(i));
    const double r_eos = i < nb ? std::max(rho[i], rho0) : rho[i];
    prho2[i] = eos.pressure(r_eos) / (r_eos * r_eos);
  }
  sph::BruteForce<double, D> search(kernel.support_radius());
  search.build(x);

  // SPS: strain rate from sum_b (m / rho_b) (v_b - v_a) (x) grad_a W_ab, then tau / rho^2
  std::vector<M> tau(N, M::Zero());
  if (t.sps) {
    const double cs_dl2 = (0.12 * n.dx) * (0.12 * n.dx), ci_dl2 = 0.0066 * n.dx * n.dx;
    for (std::size_t a = nb; a < N; ++a) {
      M grad = M::Zero();
      search.for_each_neighbour(a, [&](std::size_t b, const V& rab, double) {
        grad += (m / rho[b]) * (v[b] - v[a]) * sph::gradient(kernel, rab).transpose();
      });
      const M strain = (grad + grad.transpose()) / 2;
      const double s2 = 2 * (strain.array() * strain.array()).sum();
      const double nu_t = cs_dl2 * std::sqrt(s2);
      // tau / rho = nu_t (2 S - 2/3 tr(S) I) - 2/3 CI dl^2 |S|^2 I
      const M tau_over_rho = nu_t * (2 * strain - 2.0 / 3 * strain.trace() * M::Identity()) -
                             2.0 / 3 * ci_dl2 * s2 * M::Identity();
      tau[a] = tau_over_rho / rho[a];  // tau / rho^2
    }
  }

  Reference<D> r;
  r.a.assign(N, V::Zero());
  r.drift.assign(N, V::Zero());
  r.drho.assign(N, 0);
  r.a_scale.assign(N, 0);
  r.drho_scale.assign(N, 0);
  r.drift_scale.assign(N, 0);
  V gvec = V::Zero();
  gvec[D - 1] = -g;
  for (std::size_t a = 0; a < N; ++a) {
    const bool fluid_a = a >= nb;
    if (fluid_a) {
      r.a[a] = gvec;
      r.a_scale[a] = g;
      r.drift[a] = v[a];
      r.drift_scale[a] = v[a].norm();
    }
    search.for_each_neighbour(a, [&](std::size_t b, const V& rab, double r2) {
      const bool fluid_b = b >= nb;
      if (!fluid_a && !fluid_b) return;  // boundary-boundary pairs do not interact
      const V gw = sph::gradient(kernel, rab);
      // Round-off of a pair term is relative to the term times (1 + kappa), kappa the condition
      // number of the kernel factor at r: WendlandC2's grad_factor ~ (1 - r/R)^3 has
      // |d ln / d ln r| = 3 r / (R - r), W ~ (1 - r/R)^4 (1 + 2q) at most 4 r / (R - r) + 1, so
      // pairs near the edge of the support carry a larger relative error (a float r rounded by
      // 1e-7 R changes (R - r)^3 by 3e-7 R / (R - r) relatively).
      const double rr = std::sqrt(r2), R = kernel.support_radius();
      const double kappa = 1 + 3 * rr / (R - rr), kappa_w = 2 + 4 * rr / (R - rr);
      const V vab = v[a] - v[b];
      // Eq. 6
      const double dr = m * vab.dot(gw);
      r.drho[a] += dr;
      r.drho_scale[a] += std::abs(dr) * kappa;
      if (!fluid_a) return;
      // delta-SPH between fluid particles (Molteni & Colagrossi 2009, Fourtakas et al. 2019)
      if (t.delta > 0 && fluid_b) {
        const double psi = 2 * ((rho[a] - rho[b]) + rho0 * g * rab[D - 1] / (c0 * c0));
        const double coef = t.delta * h * c0 * rab.dot(gw) / (r2 + eta2) * m / rho[b];
        r.drho[a] += coef * psi;
        // psi is a difference of densities ~ rho0: its round-off scales with the operands
        r.drho_scale[a] += std::abs(coef) * kappa * 2 *
                           (rho[a] + rho[b] + std::abs(rho0 * g * rab[D - 1] / (c0 * c0)));
      }
      // Eqs. 8-10
      const double vr = vab.dot(rab);
      r.mu_max = std::max(r.mu_max, std::abs(h * vr / (r2 + eta2)));
      double pi = 0;
      if (t.alpha > 0 && vr < 0) {
        const double mu = h * vr / (r2 + eta2);
        pi = -t.alpha * c0 * mu / ((rho[a] + rho[b]) / 2);
        if (!fluid_b) pi *= t.wall_factor;
      }
      // Monaghan (2000): R_ab (W_ab / W(dx))^4, R_ab from the pair's negative pressures, or
      // 0.01 of both when neither is negative
      double tensile = 0;
      if (t.tensile) {
        const double f = sph::value(kernel, rab) / kernel.w(n.dx);
        const double R = (prho2[a] < 0 || prho2[b] < 0)
                             ? 0.2 * (std::max(-prho2[a], 0.0) + std::max(-prho2[b], 0.0))
                             : 0.01 * (prho2[a] + prho2[b]);
        tensile = R * f * f * f * f;
      }
      const V fp = -m * (prho2[a] + prho2[b] + pi + tensile) * gw;
      r.a[a] += fp;
      r.a_scale[a] += fp.norm() * (t.tensile ? kappa + 4 * kappa_w : kappa);
      // Eq. 12
      if (t.nu > 0) {
        const V fl = m * 4 * t.nu * rab.dot(gw) / ((rho[a] + rho[b]) * (r2 + eta2)) * vab;
        r.a[a] += fl;
        r.a_scale[a] += fl.norm() * kappa;
      }
      // Eq. 13, SPS part
      if (t.sps) {
        const V fs = m * (tau[a] + tau[b]) * gw;
        r.a[a] += fs;
        r.a_scale[a] += fs.norm() * kappa;
      }
      // XSPH
      if (t.xsph > 0 && fluid_b) {
        const V dv = t.xsph * m / ((rho[a] + rho[b]) / 2) * (-vab) * sph::value(kernel, rab);
        r.drift[a] += dv;
        r.drift_scale[a] += dv.norm() * kappa_w;
      }
    });
  }
  return r;
}

/// Fluid block (random positions, velocities, densities) in a corner of a closed tank with two
/// wall layers, boundary densities rho0 (1 +- 0.02) so that the suction clamp matters.
template <class S, int D>
struct WallScene {
  Numbers<S> n;
  sph::SolverParameters<S, D> par;
  sph::InitialParticles<S, D> init;
  double g = 9.81;

  explicit WallScene(unsigned seed) {
    init = random_block<S, D>(n, D == 3 ? 4 : 8, S(0), S(0.25), S(1.0), S(0.01), seed);
    const S side = S(D == 3 ? 6 : 10) * n.dx;
    sph::Box<S, D> tank{Vec<S, D>::Zero(), Vec<S, D>::Constant(side)};
    init.boundary = sph::tank_walls(tank, n.dx, 2, false);
    par = parameters<S, D>(n, S(-0.05), S(0.15), S(g));
  }
};

template <class Sol>
void randomise_boundary_density(Sol& s, unsigned seed) {
  using S = typename Sol::scalar_type;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  for (std::size_t i = 0; i < s.boundary_count(); ++i) s.rho()[i] = S(rho0 * (1 + 0.02 * u(rng)));
}

/// Compares the solver's rates after evaluate_rates() with the reference, to tol relative to
/// the sum of |term| of each particle.
template <class Sol>
void compare_with_reference(Sol& s, const Terms& t, double g, double tol) {
  constexpr int D = Sol::dimension;
  using S = typename Sol::scalar_type;
  Numbers<double> n;
  n.dx = double(s.parameters().dx);
  n.h = double(s.parameters().h);
  n.c0 = double(s.parameters().c0);
  n.nu = t.nu;
  REQUIRE(s.boundary_count() > 0);
  s.evaluate_rates();
  const auto r = reference(s, t, n, g);
  // worst |solver - reference| / (sum of |term|) over particles; a particle without neighbours
  // (scale 0) must get exactly 0
  double worst_a = 0, worst_drho = 0, worst_drift = 0;
  auto ratio = [](double err, double scale) {
    return scale > 0 ? err / scale : (err == 0 ? 0.0 : std::numeric_limits<double>::infinity());
  };
  std::size_t interacting = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    worst_drho = std::max(worst_drho,
                          ratio(std::abs(double(s.density_rate(i)) - r.drho[i]), r.drho_scale[i]));
    if (i < s.boundary_count()) {
      if (r.drho_scale[i] > 0) ++interacting;
      continue;
    }
    worst_a = std::max(
        worst_a, ratio((s.acceleration(i).template cast<double>() - r.a[i]).norm(), r.a_scale[i]));
    if constexpr (Sol::uses_xsph) {
      Vec<double, D> drift;
      for (int d = 0; d < D; ++d) drift[d] = double(s.drift(d)[i]);
      worst_drift = std::max(worst_drift, ratio((drift - r.drift[i]).norm(), r.drift_scale[i]));
    }
  }
  INFO("worst relative error (" << std::string(std::is_same_v<S, float> ? "float" : "double")
                                << "): a " << worst_a << ", drho " << worst_drho << ", drift "
                                << worst_drift << "; tolerance " << tol);
  CHECK(worst_a <= tol);
  CHECK(worst_drho <= tol);
  CHECK(worst_drift <= tol);
  // The next step's dt from the same evaluation (time_step.hpp, Monaghan & Kos 1999): from the
  // solver's accelerations and velocities (checked above) and the reference's mu_max, which
  // the loop takes from the viscosity where it provides mu_ab and computes itself otherwise.
  const sph::Tait<double> eos(rho0, n.c0);
  double amax = 0, vmax = 0, cmax = n.c0;
  for (std::size_t i = s.boundary_count(); i < s.size(); ++i) {
    amax = std::max(amax, s.acceleration(i).template cast<double>().norm());
    Vec<double, D> drift;
    for (int d = 0; d < D; ++d) drift[d] = double(s.drift(d)[i]);
    vmax = std::max({vmax, s.velocity(i).template cast<double>().norm(), drift.norm()});
    cmax = std::max(cmax, eos.sound_speed(double(s.density(i))));
  }
  const double courant = double(s.parameters().courant), h = n.h;
  const double nu = double(s.components().viscosity.kinematic_viscosity());
  double dt = courant * std::min(std::sqrt(h / amax), h / (cmax + r.mu_max));
  if (nu > 0) dt = std::min(dt, 0.125 * h * h / nu);
  dt = std::min(dt, 0.45 * double(s.skin()) / vmax);
  CHECK(double(s.time_step()) == doctest::Approx(dt).epsilon(tol));
  // the scene must exercise fluid-boundary interaction
  CHECK(interacting > 10);
}

template <class S>
constexpr double loop_tolerance = std::is_same_v<S, double> ? 1e-10 : 1e-4;

template <class S>
void loops_vs_reference() {
  constexpr int D = 3;
  const double tol = loop_tolerance<S>;
  SUBCASE("artificial viscosity (Eqs. 6, 8-10)") {
    WallScene<S, D> sc(11);
    using Sol = SolverOf<S, D, sph::ArtificialViscosity<S>>;
    Sol s(components<Sol>(sc.n, artificial(sc.n)), sc.par, sc.init);
    randomise_boundary_density(s, 12);
    Terms t;
    t.alpha = 0.1;
    compare_with_reference(s, t, sc.g, tol);
  }
  SUBCASE("artificial viscosity with a wall factor (DualSPHysics' ViscoBoundFactor)") {
    WallScene<S, D> sc(23);
    using Sol = SolverOf<S, D, sph::ArtificialViscosity<S>>;
    const sph::ArtificialViscosity<S> visc(
        {.alpha = S(0.1), .h = sc.n.h, .c0 = sc.n.c0, .wall_factor = S(0.3)});
    Sol s(components<Sol>(sc.n, visc), sc.par, sc.init);
    randomise_boundary_density(s, 24);
    Terms t;
    t.alpha = 0.1;
    t.wall_factor = 0.3;
    compare_with_reference(s, t, sc.g, tol);
  }
  SUBCASE("laminar viscosity (Eq. 12)") {
    WallScene<S, D> sc(13);
    using Sol = SolverOf<S, D, sph::LaminarViscosity<S>>;
    Sol s(components<Sol>(sc.n, laminar(sc.n)), sc.par, sc.init);
    randomise_boundary_density(s, 14);
    Terms t;
    t.nu = double(sc.n.nu);
    compare_with_reference(s, t, sc.g, tol);
  }
  SUBCASE("laminar viscosity + SPS (Eq. 13)") {
    WallScene<S, D> sc(15);
    using Sol = SolverOf<S, D, sph::LaminarSpsViscosity<S>>;
    Sol s(components<Sol>(sc.n, laminar_sps(sc.n)), sc.par, sc.init);
    randomise_boundary_density(s, 16);
    Terms t;
    t.nu = double(sc.n.nu);
    t.sps = true;
    compare_with_reference(s, t, sc.g, tol);
  }
  SUBCASE("artificial viscosity + XSPH drift") {
    WallScene<S, D> sc(17);
    using Sol = SolverOf<S, D, sph::ArtificialViscosity<S>, sph::NoDensityTreatment,
                         sph::Symplectic<S, D>, sph::Xsph<S>>;
    Sol s(components<Sol>(sc.n, artificial(sc.n), sph::NoDensityTreatment{}, sph::Xsph<S>(S(0.5))),
          sc.par, sc.init);
    randomise_boundary_density(s, 18);
    Terms t;
    t.alpha = 0.1;
    t.xsph = 0.5;
    compare_with_reference(s, t, sc.g, tol);
  }
  SUBCASE("artificial viscosity + tensile correction + XSPH (Monaghan 2000)") {
    WallScene<S, D> sc(21);
    using Sol = sph::Solver<S, D, sph::WendlandC2<S, D>, sph::Tait<S>, sph::ArtificialViscosity<S>,
                            sph::NoDensityTreatment, sph::Symplectic<S, D>, sph::DynamicBoundary<S>,
                            sph::Xsph<S>, sph::NoShifting, sph::TensileCorrection<S>>;
    const sph::WendlandC2<S, D> kernel(sc.n.h);
    Sol s({kernel,
           sph::Tait<S>(S(rho0), sc.n.c0),
           artificial(sc.n),
           {},
           {},
           sph::DynamicBoundary<S>(S(rho0)),
           sph::Xsph<S>(S(0.5)),
           {},
           sph::TensileCorrection<S>({.w_dx = kernel.w(sc.n.dx)})},
          sc.par, sc.init);
    randomise_boundary_density(s, 22);
    Terms t;
    t.alpha = 0.1;
    t.xsph = 0.5;
    t.tensile = true;
    compare_with_reference(s, t, sc.g, tol);
  }
  SUBCASE("artificial viscosity + delta-SPH") {
    WallScene<S, D> sc(19);
    using Sol = SolverOf<S, D, sph::ArtificialViscosity<S>, sph::DeltaSph<S>>;
    const sph::DeltaSph<S> delta(
        {.delta = S(0.1), .h = sc.n.h, .c0 = sc.n.c0, .rho0 = S(rho0), .g = S(sc.g)});
    Sol s(components<Sol>(sc.n, artificial(sc.n), delta), sc.par, sc.init);
    randomise_boundary_density(s, 20);
    Terms t;
    t.alpha = 0.1;
    t.delta = 0.1;
    compare_with_reference(s, t, sc.g, tol);
  }
  SUBCASE("no viscosity + delta-SPH (the Euler equations of the recommended dam break)") {
    WallScene<S, D> sc(25);
    using Sol = SolverOf<S, D, sph::NoViscosity<S>, sph::DeltaSph<S>>;
    const sph::DeltaSph<S> delta(
        {.delta = S(0.1), .h = sc.n.h, .c0 = sc.n.c0, .rho0 = S(rho0), .g = S(sc.g)});
    Sol s(components<Sol>(sc.n, sph::NoViscosity<S>{}, delta), sc.par, sc.init);
    randomise_boundary_density(s, 26);
    Terms t;
    t.delta = 0.1;
    compare_with_reference(s, t, sc.g, tol);
  }
}

/// NoViscosity leaves out of the loop the term that ArtificialViscosity with alpha = 0 computes
/// as zero: the two must step the same particles to the same bits.
template <class S>
void no_viscosity_is_alpha_zero() {
  constexpr int D = 3;
  WallScene<S, D> sc(27);
  using Inviscid = SolverOf<S, D, sph::NoViscosity<S>, sph::DeltaSph<S>>;
  using AlphaZero = SolverOf<S, D, sph::ArtificialViscosity<S>, sph::DeltaSph<S>>;
  const sph::DeltaSph<S> delta(
      {.delta = S(0.1), .h = sc.n.h, .c0 = sc.n.c0, .rho0 = S(rho0), .g = S(sc.g)});
  Inviscid a(components<Inviscid>(sc.n, sph::NoViscosity<S>{}, delta), sc.par, sc.init);
  AlphaZero b(
      components<AlphaZero>(
          sc.n, sph::ArtificialViscosity<S>({.alpha = 0, .h = sc.n.h, .c0 = sc.n.c0}), delta),
      sc.par, sc.init);
  for (int step = 0; step < 20; ++step) {
    a.step();
    b.step();
  }
  REQUIRE(a.time() == b.time());
  std::size_t differing = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a.position(i) != b.position(i) || a.velocity(i) != b.velocity(i) ||
        a.density(i) != b.density(i)) {
      ++differing;
    }
  }
  CHECK(differing == 0);
  // the scene must move: the comparison is not of two resting states
  CHECK(a.velocity(a.boundary_count()).norm() > 0);
}

}  // namespace

TEST_CASE("solver: fast loops match the equations evaluated pair by pair (double)") {
  SingleThread one;
  loops_vs_reference<double>();
}

TEST_CASE("solver: fast loops match the equations evaluated pair by pair (float)") {
  SingleThread one;
  loops_vs_reference<float>();
}

TEST_CASE("solver: NoViscosity steps as ArtificialViscosity with alpha = 0, bit for bit") {
  SingleThread one;
  no_viscosity_is_alpha_zero<double>();
  no_viscosity_is_alpha_zero<float>();
}
