/// Unit tests of sph::Solver: conservation of linear momentum, the fast particle loops against
/// a brute-force evaluation of the seed paper's equations (Eqs. 6, 8-10, 12, 13, XSPH and
/// delta-SPH as the components document them), the Shepard and MLS filters, the memory a
/// composition pays for, the stability monitor and the rejection of bad input.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <random>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "test_support.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

#include <sph/sph.hpp>

namespace {

using sph_test::SingleThread;

constexpr double rho0 = 1000;

template <class S, int D>
using Vec = sph::Vec<S, D>;

template <class S, int D, class Visc, class Dens = sph::NoDensityTreatment,
          class Integ = sph::Symplectic<S, D>, class Transport = sph::NoXsph>
using SolverOf = sph::Solver<S, D, sph::WendlandC2<S, D>, sph::Tait<S>, Visc, Dens, Integ,
                             sph::DynamicBoundary<S>, Transport>;

/// Numbers of a test scene: dx = 1 cm, h = 1.3 dx, c0 = 20 m/s (10 sqrt(g H) for H = 0.4 m).
template <class S>
struct Numbers {
  S dx = S(0.01);
  S h = S(1.3) * S(0.01);
  S c0 = S(20);
  S nu = S(0.05);  ///< a large laminar viscosity, so that Eq. 12 is comparable to the pressure term
};

template <class S, int D>
sph::SolverParameters<S, D> parameters(const Numbers<S>& n, S lo, S hi, S g = 0) {
  sph::SolverParameters<S, D> p;
  p.dx = n.dx;
  p.h = n.h;
  p.c0 = n.c0;
  p.rho0 = S(rho0);
  p.gravity = Vec<S, D>::Zero();
  p.gravity[D - 1] = -g;
  p.domain.lo = Vec<S, D>::Constant(lo);
  p.domain.hi = Vec<S, D>::Constant(hi);
  return p;
}

/// Components of a solver type: WendlandC2(h), Tait(rho0, c0), dynamic boundary, and the given
/// viscosity, density treatment and transport; the integrator default-constructed.
template <class Sol, class Visc, class Dens = sph::NoDensityTreatment,
          class Transport = sph::NoXsph>
typename Sol::ComponentsType components(const Numbers<typename Sol::scalar_type>& n, Visc visc,
                                        Dens dens = {}, Transport tr = {}) {
  using S = typename Sol::scalar_type;
  constexpr int D = Sol::dimension;
  // direct-initialised: Verlet's default constructor is explicit, so `{}` would not do
  using Integ =
      std::remove_reference_t<decltype(std::declval<typename Sol::ComponentsType&>().integrator)>;
  return {sph::WendlandC2<S, D>(n.h),
          sph::Tait<S>(S(rho0), n.c0),
          visc,
          dens,
          Integ(),
          sph::DynamicBoundary<S>(S(rho0)),
          tr};
}

template <class S>
sph::ArtificialViscosity<S> artificial(const Numbers<S>& n) {
  return sph::ArtificialViscosity<S>(S(0.1), n.h, n.c0);
}
template <class S>
sph::LaminarViscosity<S> laminar(const Numbers<S>& n) {
  return sph::LaminarViscosity<S>(n.nu, n.h);
}
template <class S>
sph::LaminarSpsViscosity<S> laminar_sps(const Numbers<S>& n) {
  return sph::LaminarSpsViscosity<S>(n.nu, n.h, n.dx);
}

/// A lattice block of side count^D at spacing dx from origin, each particle moved by up to
/// +-amp dx along each axis; velocities uniform in [-vmax, vmax] per axis; densities
/// rho0 (1 + drho u), u uniform in [-1, 1].
template <class S, int D>
sph::InitialParticles<S, D> random_block(const Numbers<S>& n, int count, S origin, S amp, S vmax,
                                         S drho, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  sph::Box<S, D> box{Vec<S, D>::Constant(origin), Vec<S, D>::Constant(origin + S(count) * n.dx)};
  sph::InitialParticles<S, D> init;
  init.fluid = sph::fill_box(box, n.dx);
  for (auto& p : init.fluid) {
    for (int d = 0; d < D; ++d) p[d] += S(amp * n.dx * S(u(rng)));
    Vec<S, D> v;
    for (int d = 0; d < D; ++d) v[d] = S(vmax * S(u(rng)));
    init.fluid_velocity.push_back(v);
    init.fluid_density.push_back(S(rho0 * (1 + drho * u(rng))));
  }
  return init;
}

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

// ---- the fast loops against the equations, evaluated pair by pair with BruteForce ----------

namespace {

/// What the reference evaluation includes.
struct Terms {
  double alpha = 0;  ///< artificial viscosity (Eq. 10) when > 0
  double nu = 0;     ///< laminar viscosity (Eq. 12) when > 0
  bool sps = false;  ///< SPS stress (Eq. 13), Cs = 0.12, CI = 0.0066, dl = dx
  double xsph = 0;   ///< XSPH epsilon when > 0
  double delta = 0;  ///< delta-SPH coefficient when > 0
};

template <int D>
struct Reference {
  std::vector<Vec<double, D>> a, drift;
  std::vector<double> drho;
  std::vector<double> a_scale, drho_scale, drift_scale;  ///< sums of |term|: the round-off scale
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
      double pi = 0;
      if (t.alpha > 0 && vr < 0) {
        const double mu = h * vr / (r2 + eta2);
        pi = -t.alpha * c0 * mu / ((rho[a] + rho[b]) / 2);
      }
      const V fp = -m * (prho2[a] + prho2[b] + pi) * gw;
      r.a[a] += fp;
      r.a_scale[a] += fp.norm() * kappa;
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
  SUBCASE("artificial viscosity + delta-SPH") {
    WallScene<S, D> sc(19);
    using Sol = SolverOf<S, D, sph::ArtificialViscosity<S>, sph::DeltaSph<S>>;
    const sph::DeltaSph<S> delta(S(0.1), sc.n.h, sc.n.c0, S(rho0), S(sc.g));
    Sol s(components<Sol>(sc.n, artificial(sc.n), delta), sc.par, sc.init);
    randomise_boundary_density(s, 20);
    Terms t;
    t.alpha = 0.1;
    t.delta = 0.1;
    compare_with_reference(s, t, sc.g, tol);
  }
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

// ---- density filters ------------------------------------------------------------------------

namespace {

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

// ---- memory: a scene pays only for what it composes -----------------------------------------

namespace {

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
  // SPS adds the D (D + 1) / 2 components of tau over all particles; laminar alone adds none.
  using Lam = SolverOf<S, D, sph::LaminarViscosity<S>>;
  using Sps = SolverOf<S, D, sph::LaminarSpsViscosity<S>>;
  const double art0 = bytes_after<Sym>(0, sc, art);
  CHECK(bytes_after<Lam>(0, sc, laminar(sc.n)) == art0);
  CHECK(bytes_after<Sps>(0, sc, laminar_sps(sc.n)) - art0 ==
        doctest::Approx(D * (D + 1) / 2 * sz).epsilon(1e-12));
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
  // The tau arrays are the whole difference. sizeof is a multiple of the alignment, which is 16
  // where Eigen aligns a member (Vec<double, 2> in the parameters), so there the difference is
  // the tau arrays rounded to it; were tau stored regardless, the difference would be 0.
  constexpr std::size_t tau_bytes = WithSps::tau_size * sizeof(std::vector<S>);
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

// ---- stability monitor ----------------------------------------------------------------------

namespace {

using S2 = double;
using Sol2 = SolverOf<S2, 2, sph::ArtificialViscosity<S2>>;

/// A 2D solver over the given fluid particles (rest density, zero velocity unless given).
Sol2 monitor_solver(std::vector<Vec<S2, 2>> fluid, std::vector<Vec<S2, 2>> vel = {},
                    double min_dt = 1e-8, double min_distance_fraction = 0) {
  const Numbers<S2> n;
  sph::InitialParticles<S2, 2> init;
  init.fluid = std::move(fluid);
  init.fluid_velocity = std::move(vel);
  auto par = parameters<S2, 2>(n, 0.0, 1.0);
  par.monitor.min_time_step = min_dt;
  par.monitor.min_distance_fraction = min_distance_fraction;
  return Sol2(components<Sol2>(n, artificial(n)), par, init);
}

std::size_t index_of_id(const Sol2& s, std::uint32_t id) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.id(i) == id) return i;
  }
  return s.size();
}

/// A failed solver stays failed: step() returns the same diagnosis and advances nothing.
void check_stays_failed(Sol2& s, const sph::Diagnosis& d) {
  const double t = s.time();
  const long steps = s.counters().steps, evals = s.counters().evaluations;
  const auto x0 = s.position(s.boundary_count());
  const auto again = s.step();
  REQUIRE(again);
  CHECK(again->check == d.check);
  CHECK(again->particle == d.particle);
  CHECK(again->time == d.time);
  CHECK(again->step == d.step);
  CHECK((again->value == d.value || (std::isnan(again->value) && std::isnan(d.value))));
  CHECK(s.time() == t);
  CHECK(s.counters().steps == steps);
  CHECK(s.counters().evaluations == evals);
  CHECK(s.position(s.boundary_count()) == x0);
  REQUIRE(s.failure());
  CHECK(s.failure()->check == d.check);
}

void check_reported(const Sol2& s, const sph::Diagnosis& d) {
  CHECK(d.time == s.time());
  CHECK(d.time > 0);
  CHECK(d.step == s.counters().steps);
  CHECK(d.particle < s.size());
  CHECK(!d.quantity.empty());
  const std::string msg = d.message();
  INFO(msg);
  CHECK(msg.find(sph::to_string(d.check)) != std::string::npos);
  CHECK(msg.find(d.quantity) != std::string::npos);
  CHECK(msg.find("particle " + std::to_string(d.particle)) != std::string::npos);
}

}  // namespace

TEST_CASE("monitor: a water column with far too small c0 and courant = 1 is caught") {
  SingleThread one;
  // 2D column 0.2 x 0.4 m in a tank; c0 = 0.5 m/s instead of 10 sqrt(g H) = 20 m/s: the Tait
  // pressure scale B = rho0 c0^2 / 7 = 36 Pa cannot hold a 0.4 m column (rho0 g H = 3.9 kPa),
  // the fluid compresses by far more than the 30% band within the first time steps.
  using S = double;
  Numbers<S> n;
  n.dx = 0.02;
  n.h = 1.3 * n.dx;
  n.c0 = 0.5;
  sph::InitialParticles<S, 2> init;
  init.fluid = sph::fill_box(sph::Box<S, 2>{{0, 0}, {0.2, 0.4}}, n.dx);
  init.boundary = sph::tank_walls(sph::Box<S, 2>{{0, 0}, {0.8, 0.6}}, n.dx, 2, true);
  auto par = parameters<S, 2>(n, -0.1, 1.0, 9.81);
  par.courant = 1.0;
  Sol2 s(components<Sol2>(n, artificial(n)), par, init);
  std::optional<sph::Diagnosis> fail;
  for (int k = 0; k < 200 && !fail; ++k) fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::density_out_of_band);
  const std::size_t i = index_of_id(s, fail->particle);
  REQUIRE(i < s.size());
  CHECK(s.is_fluid(i));
  CHECK(fail->value == s.density(i));
  CHECK(std::abs(fail->value / rho0 - 1) > 0.3);
  check_stays_failed(s, *fail);
}

TEST_CASE("monitor: a fluid particle shot out of the domain -> left_domain") {
  SingleThread one;
  // domain [0, 1]^2; at 1e4 m/s the neighbour-search limit sets dt = 0.45 skin / |v| =
  // 7.0e-8 s (skin = 0.12 h), which carries the particle 7.0e-4 m, from x = 0.9999 past hi = 1.
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.9999, 0.5}, {0.5, 0.8}};
  std::vector<Vec<S2, 2>> vel{{0, 0}, {1e4, 0}, {0, 0}};
  auto s = monitor_solver(fluid, vel);
  const auto fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::left_domain);
  CHECK(fail->particle == 1);  // the id given at construction (no boundary particles)
  CHECK(fail->quantity == "position along axis 0");
  CHECK(fail->value > 1.0);
  CHECK(fail->value == s.position(index_of_id(s, 1))[0]);
  check_stays_failed(s, *fail);
}

/// Index of the particle with the given id, or s.size().
template <class Sol>
std::size_t index_of(const Sol& s, std::uint32_t id) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.id(i) == id) return i;
  }
  return s.size();
}

/// The scene of the left_domain test with removals allowed: the shot particle goes, the run goes
/// on. With Verlet the removed particle's v^{n-1} must go with it: otherwise the resting
/// particle after it would inherit its 1e4 m/s.
template <class Sol>
void removes_failed_particles() {
  SingleThread one;
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.9999, 0.5}, {0.5, 0.8}, {0.8, 0.2}};
  std::vector<Vec<S2, 2>> vel{{0, 0}, {1e4, 0}, {0, 0}, {0, 0}};
  const Numbers<S2> n;
  sph::InitialParticles<S2, 2> init;
  init.fluid = fluid;
  init.fluid_velocity = vel;
  auto par = parameters<S2, 2>(n, 0.0, 1.0);
  par.monitor.max_excluded = 2;
  Sol s(components<Sol>(n, artificial(n)), par, init);
  REQUIRE(!s.step());
  REQUIRE(s.exclusions().size() == 1);
  const sph::Exclusion& e = s.exclusions()[0];
  CHECK(e.check == sph::FailureCheck::left_domain);
  CHECK(e.particle == 1);
  CHECK(e.value > 1.0);
  CHECK(e.time == s.time());
  CHECK(e.step == 1);
  CHECK(s.fluid_count() == 3);
  CHECK(index_of(s, 1) == s.size());  // gone
  for (int k = 0; k < 3; ++k) REQUIRE(!s.step());
  for (std::uint32_t id : {0u, 2u, 3u}) {
    const std::size_t i = index_of(s, id);
    REQUIRE(i < s.size());
    CHECK(s.position(i) == fluid[id]);  // at rest, alone: untouched
  }
  // Verlet would overwrite a poked density with rho^{n-1} + 2 dt drho/dt: the rest is
  // checked with the one-step schemes.
  using Integ = std::remove_cvref_t<decltype(s.components().integrator)>;
  if constexpr (std::is_same_v<Integ, sph::Verlet<S2, 2>>) return;
  // A density out of band: removed too, the second and last removal allowed.
  s.rho()[index_of(s, 2)] = 3 * rho0;
  REQUIRE(!s.step());
  REQUIRE(s.exclusions().size() == 2);
  CHECK(s.exclusions()[1].check == sph::FailureCheck::density_out_of_band);
  CHECK(s.exclusions()[1].particle == 2);
  CHECK(s.exclusions()[1].value == 3 * rho0);
  CHECK(s.fluid_count() == 2);
  // A third failure is beyond max_excluded: it stops the run with its diagnosis.
  s.rho()[index_of(s, 3)] = 3 * rho0;
  const auto fail = s.step();
  REQUIRE(fail);
  CHECK(fail->check == sph::FailureCheck::density_out_of_band);
  CHECK(fail->particle == 3);
  CHECK(s.exclusions().size() == 2);
  CHECK(s.fluid_count() == 2);
}

TEST_CASE("monitor: with max_excluded a particle out of the domain or the band is removed") {
  SUBCASE("symplectic") { removes_failed_particles<Sol2>(); }
  SUBCASE("Verlet (history per particle)") {
    removes_failed_particles<SolverOf<S2, 2, sph::ArtificialViscosity<S2>, sph::NoDensityTreatment,
                                      sph::Verlet<S2, 2>>>();
  }
}

TEST_CASE("monitor: two fluid particles almost on top of each other -> particles_too_close") {
  SingleThread one;
  // The check is off by default; with a threshold of 0.01 dx, half of it apart, at rest, at
  // rho0: p = 0 and v = 0, so nothing moves; the first step's neighbour sums see the pair
  // closer than min_distance_fraction dx.
  CHECK(sph::MonitorSettings{}.min_distance_fraction == 0);
  const double dx = Numbers<S2>().dx, threshold = 0.01;
  const double apart = 0.5 * threshold;
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.5, 0.5}, {0.5 + apart * dx, 0.5}, {0.8, 0.3}};
  auto s = monitor_solver(fluid, {}, 1e-8, threshold);
  const auto fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::particles_too_close);
  CHECK((fail->particle == 1 || fail->particle == 2));
  CHECK(fail->value == doctest::Approx(apart).epsilon(1e-6));
  check_stays_failed(s, *fail);
}

TEST_CASE("monitor: a time step below min_time_step -> time_step_collapse") {
  SingleThread one;
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.5, 0.5}};
  auto s = monitor_solver(fluid, {}, 1.0);  // dt = 0.2 h / c0 = 1.3e-4 s < 1 s
  const auto fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::time_step_collapse);
  CHECK(fail->value == doctest::Approx(0.2 * Numbers<S2>().h / Numbers<S2>().c0).epsilon(1e-12));
  check_stays_failed(s, *fail);
}

TEST_CASE("monitor: a fast particle is kept within the skin by the time step") {
  SingleThread one;
  // A 6 x 6 block at rest and one isolated fluid particle moving at c0: nothing interacts with
  // it, so without the neighbour-search limit dt = C h / c0 and it would move 2 C h = 0.4 h in
  // a step, beyond skin / 2 = 0.06 h. The limit dt <= 0.45 skin / |v|max binds instead.
  const Numbers<S2> n;
  std::vector<Vec<S2, 2>> fluid = sph::fill_box(sph::Box<S2, 2>{{0.1, 0.1}, {0.16, 0.16}}, n.dx);
  std::vector<Vec<S2, 2>> vel(fluid.size(), Vec<S2, 2>::Zero());
  fluid.push_back({0.5, 0.5});
  vel.push_back({n.c0, 0});
  auto s = monitor_solver(fluid, vel);
  for (int k = 0; k < 20; ++k) REQUIRE_FALSE(s.step());
  const double skin = 0.12 * double(n.h);
  CHECK(double(s.last_time_step()) == doctest::Approx(0.45 * skin / double(n.c0)).epsilon(1e-9));
}

TEST_CASE("monitor: a particle displaced beyond skin / 2 within a step is reported") {
  SingleThread one;
  // An isolated particle at rest under a huge gravity g, Courant number 1: dt = sqrt(h / g)
  // (below h / c0), and the symplectic step moves it g dt^2 / 2 = h / 2, beyond skin / 2 =
  // 0.3 h (skin = 0.6 h at C = 1). Its speed at the start of the step is 0, so the time step's
  // neighbour-search limit cannot see it coming; the exact displacement check must.
  const Numbers<S2> n;
  sph::InitialParticles<S2, 2> init;
  init.fluid = {{0.5, 0.9}};
  const std::uint32_t lonely = 0;
  auto par = parameters<S2, 2>(n, 0.0, 1.0, 1e6);
  par.courant = 1;
  Sol2 s(components<Sol2>(n, artificial(n)), par, init);
  const auto fail = s.step();
  REQUIRE(fail);
  CHECK(fail->check == sph::FailureCheck::moved_beyond_skin);
  CHECK(fail->particle == lonely);
  const double dt = double(s.last_time_step());
  CHECK(dt == doctest::Approx(std::sqrt(double(n.h) / 1e6)).epsilon(1e-9));
  CHECK(fail->value == doctest::Approx(1e6 * dt * dt / 2 / (0.6 * double(n.h) / 2)).epsilon(1e-6));
  check_stays_failed(s, *fail);
}

TEST_CASE("monitor: a non-finite velocity -> non_finite") {
  SingleThread one;
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.5, 0.5}};
  auto s = monitor_solver(fluid);
  s.v(0)[s.boundary_count() + 1] = std::numeric_limits<double>::quiet_NaN();
  const auto fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::non_finite);
  check_stays_failed(s, *fail);
}

/// A floor of three wall rows under a fluid block that moves up, away from it, at 1 m/s, no
/// gravity: the walls' continuity rate is negative until the block has left their kernel.
/// c0 = 1 m/s: the tension the block's own expanded bottom feels (~ c0^2 / h) stays below
/// what would stop it, so it leaves and takes its share of the walls' kernel sums with it.
Numbers<S2> leaving_numbers() {
  Numbers<S2> n;
  n.c0 = 1;
  return n;
}

Sol2 leaving_block(bool clamp_suction) {
  const Numbers<S2> n = leaving_numbers();
  sph::InitialParticles<S2, 2> init;
  init.boundary = sph::fill_box(sph::Box<S2, 2>{{0, -3 * n.dx}, {0.2, 0}}, n.dx);
  init.fluid = sph::fill_box(sph::Box<S2, 2>{{0, 0}, {0.2, 0.1}}, n.dx);
  init.fluid_velocity.assign(init.fluid.size(), Vec<S2, 2>(0, 1));
  auto par = parameters<S2, 2>(n, -0.1, 0.5);
  par.monitor.density_band = 1;  // the fluid's bottom rows expand too: not what is tested
  auto comps = components<Sol2>(n, artificial(n));
  comps.boundary = sph::DynamicBoundary<S2>(rho0, clamp_suction);
  return Sol2(comps, par, init);
}

double lowest_wall_density(const Sol2& s) {
  double lowest = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < s.boundary_count(); ++i) lowest = std::min(lowest, s.density(i));
  return lowest;
}

TEST_CASE("dynamic boundary: clamp_suction keeps a wall that fluid leaves at rho0") {
  SingleThread one;
  // 30 steps of about 2.6e-3 s: the block rises more than 2h = 2.6 cm, out of the walls' reach.
  auto clamped = leaving_block(true);
  auto free = leaving_block(false);
  double lowest_clamped = rho0;
  for (int k = 0; k < 30; ++k) {
    REQUIRE(!clamped.step());
    REQUIRE(!free.step());
    lowest_clamped = std::min(lowest_clamped, lowest_wall_density(clamped));
  }
  CHECK(lowest_clamped == rho0);  // kept at max(rho, rho0) after every step
  // Without the clamp the walls keep the deficit the block left: well below rho0, and no
  // pressure until an impact has made it up.
  const double lowest_free = lowest_wall_density(free);
  MESSAGE("lowest wall density without clamp_suction: " << lowest_free << " kg/m^3");
  CHECK(lowest_free < 0.9 * rho0);
  CHECK(free.pressure(0) ==
        doctest::Approx(sph::Tait<S2>(rho0, leaving_numbers().c0).pressure(free.density(0))));
}

TEST_CASE("monitor: a wall density at or below zero -> density_out_of_band") {
  SingleThread one;
  auto s = leaving_block(false);
  REQUIRE(!s.step());
  s.rho()[0] = -1;  // what a long enough suction does without clamp_suction
  const auto fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::density_out_of_band);
  CHECK(fail->quantity == "boundary density");
  CHECK(fail->value <= 0);
  check_stays_failed(s, *fail);
  // with the clamp the same poke is repaired before the next evaluation
  auto clamped = leaving_block(true);
  REQUIRE(!clamped.step());
  clamped.rho()[0] = -1;
  CHECK(!clamped.step());
  CHECK(clamped.density(0) >= rho0);
}

TEST_CASE("monitor: a quiet scene raises nothing") {
  SingleThread one;
  // the control: the same kind of scene as above with nothing wrong runs without a diagnosis
  const Numbers<S2> n;
  auto s = monitor_solver(sph::fill_box(sph::Box<S2, 2>{{0.1, 0.1}, {0.2, 0.2}}, n.dx));
  for (int k = 0; k < 10; ++k) REQUIRE(!s.step());
  CHECK(!s.failure());
  CHECK(s.counters().steps == 10);
}

// ---- bad input ------------------------------------------------------------------------------

namespace {

void check_rejected(const sph::SolverParameters<S2, 2>& par,
                    const sph::InitialParticles<S2, 2>& init, const std::string& name,
                    double kernel_h = -1) {
  Numbers<S2> n;
  if (kernel_h > 0) n.h = kernel_h;
  auto comps = components<Sol2>(n, artificial(Numbers<S2>()));
  try {
    Sol2 s(comps, par, init);
    FAIL("accepted bad " << name);
  } catch (const sph::invalid_argument& e) {
    INFO(e.what());
    // "sph: <name> = <value>: ..." or "sph: <name> lies outside ...": the message starts with it
    CHECK(std::string(e.what()).rfind("sph: " + name + " ", 0) == 0);
  }
}

}  // namespace

TEST_CASE("solver: the constructor rejects bad input and names the parameter") {
  SingleThread one;
  const Numbers<S2> n;
  const auto good = parameters<S2, 2>(n, 0.0, 1.0);
  sph::InitialParticles<S2, 2> init;
  init.fluid = sph::fill_box(sph::Box<S2, 2>{{0.1, 0.1}, {0.2, 0.2}}, n.dx);
  // the good configuration is accepted
  CHECK_NOTHROW(Sol2(components<Sol2>(n, artificial(n)), good, init));
  {
    auto p = good;
    p.courant = 1.0;  // the closed end of (0, 1]
    CHECK_NOTHROW(Sol2(components<Sol2>(n, artificial(n)), p, init));
  }
  for (double bad : {0.0, -0.01, std::nan("")}) {
    auto p = good;
    p.dx = bad;
    check_rejected(p, init, "dx");
  }
  for (double bad : {0.0, -0.013}) {
    auto p = good;
    p.h = bad;
    check_rejected(p, init, "h");
  }
  for (double bad : {0.0, -20.0}) {
    auto p = good;
    p.c0 = bad;
    check_rejected(p, init, "c0");
  }
  for (double bad : {0.0, -0.1, 1.0001, 2.0}) {
    auto p = good;
    p.courant = bad;
    check_rejected(p, init, "courant");
  }
  {
    auto bad_init = init;
    bad_init.fluid[3] = {1.5, 0.5};
    check_rejected(good, bad_init, "fluid particle 3");
    bad_init.fluid[3] = {0.5, -0.001};
    check_rejected(good, bad_init, "fluid particle 3");
  }
  check_rejected(good, init, "kernel h", 1.5 * n.h);
}
