/// Tests of the time integrators (the seed paper's Eqs. 15-21) on a system of uncoupled harmonic
/// oscillators x'' = -omega^2 x with drift V = v and density rate D = -k rho, which has the exact
/// solution x(t) = x0 cos(omega t) + v0/omega sin(omega t), rho(t) = rho0 exp(-k t). The
/// integrators see it only through sph::IntegrableSystem, as they see an SPH particle set.
///
/// Checked: the measured order of convergence at a fixed final time (Predictor-Corrector,
/// Verlet without the first-order re-coupling step, Symplectic, and Verlet with the default
/// M = 40, which stays second order), the energy behaviour over 1e5 steps (bounded for Symplectic,
/// the exact RK2 growth for Predictor-Corrector), the second-order density update of Symplectic
/// (Monaghan 2005), that particles outside moving() do not move, and that rates are evaluated
/// evaluations_per_step times per step.
#include <doctest/doctest.h>

#include "test_support.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <utility>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

#include <sph/integrator/concepts.hpp>
#include <sph/integrator/predictor_corrector.hpp>
#include <sph/integrator/symplectic.hpp>
#include <sph/integrator/verlet.hpp>

namespace {

/// Uncoupled oscillators; particle i has angular frequency omega[i] along every axis (scaled by
/// 1 + 0.3 d along axis d so that the axes differ). Particles [0, fixed) are not in moving() but
/// are in evolving(): like dynamic boundary particles, their density evolves but they stay put.
template <class S, int D>
class Oscillators {
 public:
  using scalar_type = S;
  static constexpr int dimension = D;

  Oscillators(std::vector<S> omega, S k, S dt, std::size_t fixed = 0)
      : omega_(std::move(omega)), k_(k), dt_(dt), fixed_(fixed) {
    const std::size_t n = omega_.size();
    for (int d = 0; d < D; ++d) {
      x_[d].assign(n, S(0));
      v_[d].assign(n, S(0));
      a_[d].assign(n, S(0));
    }
    rho_.assign(n, S(1000));
    drho_.assign(n, S(0));
    for (std::size_t i = 0; i < n; ++i) {
      for (int d = 0; d < D; ++d) {
        x_[d][i] = x0(i, d);
        v_[d][i] = v0(i, d);
      }
    }
  }

  std::pair<std::size_t, std::size_t> moving() const { return {fixed_, omega_.size()}; }
  std::pair<std::size_t, std::size_t> evolving() const { return {0, omega_.size()}; }
  S* x(int d) { return x_[d].data(); }
  S* v(int d) { return v_[d].data(); }
  S* a(int d) { return a_[d].data(); }
  S* drift(int d) { return v_[d].data(); }
  S* rho() { return rho_.data(); }
  S* drho() { return drho_.data(); }
  void evaluate_rates() {
    ++evaluations;
    for (std::size_t i = 0; i < omega_.size(); ++i) {
      for (int d = 0; d < D; ++d) a_[d][i] = -omega2(i, d) * x_[d][i];
      drho_[i] = -k_ * rho_[i];
    }
  }
  S time_step() const { return dt_; }

  S omega(std::size_t i, int d) const { return omega_[i] * (1 + S(0.3) * S(d)); }
  S omega2(std::size_t i, int d) const { return omega(i, d) * omega(i, d); }
  static S x0(std::size_t i, int d) { return S(1) - S(0.2) * S(i) + S(0.1) * S(d); }
  static S v0(std::size_t i, int d) { return S(0.3) + S(0.1) * S(i) - S(0.2) * S(d); }

  S exact_x(std::size_t i, int d, S t) const {
    const S w = omega(i, d);
    return x0(i, d) * std::cos(w * t) + v0(i, d) / w * std::sin(w * t);
  }
  S exact_rho(S t) const { return S(1000) * std::exp(-k_ * t); }

  /// Total energy sum_i sum_d (v^2 + omega^2 x^2) / 2 of the moving particles.
  S energy() const {
    S e = 0;
    for (std::size_t i = fixed_; i < omega_.size(); ++i) {
      for (int d = 0; d < D; ++d) e += (v_[d][i] * v_[d][i] + omega2(i, d) * x_[d][i] * x_[d][i]) / 2;
    }
    return e;
  }

  std::size_t size() const { return omega_.size(); }
  std::size_t fixed() const { return fixed_; }
  S position(std::size_t i, int d) const { return x_[d][i]; }
  S velocity(std::size_t i, int d) const { return v_[d][i]; }
  S density(std::size_t i) const { return rho_[i]; }

  long evaluations = 0;

 private:
  std::vector<S> omega_;
  S k_, dt_;
  std::size_t fixed_;
  std::array<std::vector<S>, D> x_, v_, a_;
  std::vector<S> rho_, drho_;
};

using Sys = Oscillators<double, 2>;
static_assert(sph::IntegrableSystem<Sys>, "the test oscillators must satisfy IntegrableSystem");
static_assert(sph::Integrator<sph::PredictorCorrector<double, 2>, Sys>,
              "PredictorCorrector must advance any IntegrableSystem");
static_assert(sph::Integrator<sph::Verlet<double, 2>, Sys>,
              "Verlet must advance any IntegrableSystem");
static_assert(sph::Integrator<sph::Symplectic<double, 2>, Sys>,
              "Symplectic must advance any IntegrableSystem");

using sph_test::SingleThread;

constexpr double t_end = 3.0;
const std::vector<double> omegas{1.0, 2.5, 0.7};  // particle 0 is the fixed one where used
constexpr double decay = 0.7;                      // k in d rho/dt = -k rho

struct Errors {
  double x = 0;    ///< max |x - x_exact| over moving particles and axes at t_end
  double rho = 0;  ///< max |rho - rho_exact| / rho0 over all particles at t_end
};

/// Runs n steps of dt = t_end / n with a fresh integrator made by make() and returns the errors.
template <class Make>
Errors run_to_end(Make make, int n, std::size_t fixed = 0) {
  const double dt = t_end / n;
  Sys sys(omegas, decay, dt, fixed);
  auto integrator = make();
  double t = 0;
  for (int s = 0; s < n; ++s) t += integrator.step(sys);
  CHECK(t == doctest::Approx(t_end).epsilon(1e-12));
  Errors e;
  for (std::size_t i = fixed; i < sys.size(); ++i) {
    for (int d = 0; d < 2; ++d) e.x = std::max(e.x, std::abs(sys.position(i, d) - sys.exact_x(i, d, t_end)));
  }
  for (std::size_t i = 0; i < sys.size(); ++i) {
    e.rho = std::max(e.rho, std::abs(sys.density(i) - sys.exact_rho(t_end)) / 1000);
  }
  return e;
}

/// Observed orders log2(e(dt) / e(dt/2)) for n = n0, 2 n0, ..., 2^levels n0 steps.
struct Orders {
  std::vector<double> x, rho;
};

template <class Make>
Orders measured_orders(Make make, int n0, int levels) {
  Orders o;
  Errors prev = run_to_end(make, n0);
  for (int l = 1; l <= levels; ++l) {
    const Errors cur = run_to_end(make, n0 << l);
    o.x.push_back(std::log2(prev.x / cur.x));
    o.rho.push_back(std::log2(prev.rho / cur.rho));
    prev = cur;
  }
  return o;
}

/// Second order: every halving of dt divides the error by 4 up to higher-order terms; with
/// omega dt <= 3.25 * 3 / 80 = 0.12 (largest omega 2.5, times 1.3 on axis 1) the relative
/// corrections, O((omega dt)^2) ~ 1.5%, shift the observed order by well under 0.1, so it lies
/// in [1.8, 2.2].
void check_second_order(const std::vector<double>& orders, const char* what) {
  for (std::size_t k = 0; k < orders.size(); ++k) {
    INFO(what << ": observed order " << orders[k] << " at level " << k + 1);
    CHECK(orders[k] >= 1.8);
    CHECK(orders[k] <= 2.2);
  }
}

}  // namespace

TEST_CASE("integrators: second-order convergence of the position at a fixed final time") {
  SingleThread one;
  constexpr int n0 = 80, levels = 4;  // 80 ... 1280 steps over t = 3
  SUBCASE("predictor-corrector") {
    const Orders o = measured_orders([] { return sph::PredictorCorrector<double, 2>(); }, n0, levels);
    check_second_order(o.x, "predictor-corrector position");
    check_second_order(o.rho, "predictor-corrector density");
  }
  SUBCASE("symplectic") {
    const Orders o = measured_orders([] { return sph::Symplectic<double, 2>(); }, n0, levels);
    check_second_order(o.x, "symplectic position");
    // rho^{n+1} = rho^n (2 - eps) / (2 + eps), eps = k dt: the (1,1) Pade approximant of
    // exp(-k dt), local error O(dt^3), so second order globally.
    check_second_order(o.rho, "symplectic density");
  }
  SUBCASE("verlet, leapfrog part only (every_m larger than the step count)") {
    // Only the very first step is the first-order Eq. 19 (local error O(dt^2), once), so the
    // global error is O(dt^2).
    const Orders o = measured_orders([] { return sph::Verlet<double, 2>(1 << 30); }, n0, levels);
    check_second_order(o.x, "verlet (leapfrog) position");
    check_second_order(o.rho, "verlet (leapfrog) density");
  }
}

TEST_CASE("integrators: Verlet with the default M = 40 is still second order") {
  // Every M steps Eq. 19 sets v^{n+1} = v^n + dt F^n (local error O(dt^2)). This does not add
  // up over the t_end / (M dt) resets: v^{n+1} belongs to the other leapfrog chain than v^n, so
  // the reset overwrites that chain with this one's value plus O(dt^2), and the next reset
  // overwrites it again; the two chains differ by O(dt^2) only, and the position, which moves
  // with both, collects dt * O(dt^2) per step: O(dt^2) globally. The offset makes the error
  // constant larger and the pattern of resets relative to t_end makes the observed order
  // fluctuate at coarse dt (measured: 1.36 between n = 160 and 320), so the asymptotic band
  // [1.8, 2.2] is checked from n = 640 (omega dt <= 0.015) on (measured: 1.92, 1.96, 1.98 for
  // the position, 2.08, 2.04, 2.02 for the density).
  SingleThread one;
  CHECK(sph::Verlet<double, 2>().every_m() == 40);
  const Orders o = measured_orders([] { return sph::Verlet<double, 2>(); }, 640, 3);
  check_second_order(o.x, "verlet (M = 40) position");
  check_second_order(o.rho, "verlet (M = 40) density");
}

TEST_CASE("integrators: particles outside moving() keep position and velocity, density evolves") {
  SingleThread one;
  auto check_fixed = [](auto integrator) {
    Sys sys(omegas, decay, 0.01, 1);
    for (int s = 0; s < 50; ++s) integrator.step(sys);
    for (int d = 0; d < 2; ++d) {
      CHECK(sys.position(0, d) == Sys::x0(0, d));
      CHECK(sys.velocity(0, d) == Sys::v0(0, d));
    }
    // the density of particle 0 (in evolving()) follows exp(-k t): second order, dt = 0.01,
    // t = 0.5: error ~ (k dt)^2 k t / 12 << 1e-4 relative.
    CHECK(std::abs(sys.density(0) / sys.exact_rho(0.5) - 1) < 1e-4);
    CHECK(sys.evaluations == 50 * decltype(integrator)::evaluations_per_step);
  };
  check_fixed(sph::PredictorCorrector<double, 2>());
  check_fixed(sph::Symplectic<double, 2>());
  check_fixed(sph::Verlet<double, 2>());
}

namespace {

/// Energy record of a single oscillator omega = 1 over n steps of dt.
template <class Integrator>
std::vector<double> energy_history(Integrator integrator, double dt, int n) {
  Oscillators<double, 1> sys({1.0}, 0.0, dt);
  std::vector<double> e;
  e.reserve(std::size_t(n) + 1);
  e.push_back(sys.energy());
  for (int s = 0; s < n; ++s) {
    integrator.step(sys);
    e.push_back(sys.energy());
  }
  return e;
}

/// max |E - E0| / E0 over steps [b, e).
double max_rel_error(const std::vector<double>& e, std::size_t b, std::size_t end) {
  double m = 0;
  for (std::size_t k = b; k < end; ++k) m = std::max(m, std::abs(e[k] - e[0]) / e[0]);
  return m;
}

}  // namespace

TEST_CASE("integrators: energy over 1e5 steps, bounded for Symplectic, drifting for PC") {
  SingleThread one;
  constexpr int n = 100000;
  constexpr double dt = 0.05;  // omega dt = 0.05, about 796 periods
  constexpr double wh2 = dt * dt;
  const std::size_t tenth = n / 10;

  SUBCASE("symplectic: bounded") {
    const auto e = energy_history(sph::Symplectic<double, 1>(), dt, n);
    const double first = max_rel_error(e, 0, tenth + 1);
    const double last = max_rel_error(e, std::size_t(n) - tenth, std::size_t(n) + 1);
    // Position Verlet (drift-kick-drift) conserves H~ = (1 - q) v^2 / 2 + w^2 x^2 / 2 exactly,
    // q = (w dt)^2 / 4, so E = H~ + q v^2 / 2 stays in [H~, H~ / (1 - q)] for ever; from x0, v0
    // the largest relative departure is q max(v0^2/2, (E0 - v0^2/2) / (1 - q)) / E0
    // (5.74e-4 here, below (w dt)^2 / 4 / (1 - q) = 6.3e-4 for any start), and round-off over 1e5
    // steps adds ~1e-11.
    const double q = wh2 / 4;
    const double x0 = Oscillators<double, 1>::x0(0, 0), v0 = Oscillators<double, 1>::v0(0, 0);
    const double e0 = (v0 * v0 + x0 * x0) / 2;
    const double bound = q * std::max(v0 * v0 / 2, (e0 - v0 * v0 / 2) / (1 - q)) / e0;
    INFO("max relative energy error: first tenth " << first << ", last tenth " << last
                                                    << ", bound " << bound);
    CHECK(first <= bound * (1 + 1e-6) + 1e-10);
    CHECK(last <= bound * (1 + 1e-6) + 1e-10);
    CHECK(last < 1e-3);
    // no growth: ~80 periods in each tenth reach the same extreme of the bounded oscillation.
    CHECK(last <= first * 1.01 + 1e-12);
    // and the extreme is attained (within the sampling of one step, w dt = 0.05: 1%)
    CHECK(first >= 0.99 * bound);
  }
  SUBCASE("predictor-corrector: grows by the RK2 amplification every step") {
    const auto e = energy_history(sph::PredictorCorrector<double, 1>(), dt, n);
    // The midpoint map of the oscillator is (1 - (w dt)^2/2) I + dt J, a scaled rotation: the
    // energy is multiplied by exactly 1 + (w dt)^4 / 4 every step, so E_n/E0 - 1 =
    // (1 + (w dt)^4/4)^n - 1: 0.01575 after 1e4 steps, 0.1691 after 1e5 (almost linear in n).
    const double g = 1 + wh2 * wh2 / 4;
    const double at_tenth = (e[tenth] - e[0]) / e[0];
    const double at_end = (e[std::size_t(n)] - e[0]) / e[0];
    INFO("relative energy error after n/10 steps " << at_tenth << ", after n steps " << at_end);
    CHECK(at_tenth == doctest::Approx(std::pow(g, double(tenth)) - 1).epsilon(1e-6));
    CHECK(at_end == doctest::Approx(std::pow(g, double(n)) - 1).epsilon(1e-6));
    CHECK(at_end > 5 * at_tenth);             // clearly larger ...
    CHECK(at_end / at_tenth > 9.0);           // ... and roughly linear (exactly 10.74)
    CHECK(at_end / at_tenth < 12.0);
    // monotone growth: no step lowers the energy
    bool monotone = true;
    for (std::size_t k = 1; k < e.size(); ++k) monotone = monotone && e[k] >= e[k - 1];
    CHECK(monotone);
  }
}

TEST_CASE("integrators: Symplectic density update is the (1,1) Pade step of d rho/dt = -k rho") {
  // One step from rho^n: eps = k dt exactly (D^{n+1/2} / rho^{n+1/2} = -k), so
  // rho^{n+1} = rho^n (2 - k dt) / (2 + k dt), for any rho^n.
  SingleThread one;
  const double k = 0.7, dt = 0.1;
  Sys sys(omegas, k, dt);
  sph::Symplectic<double, 2> integrator;
  integrator.step(sys);
  CHECK(sys.density(1) == doctest::Approx(1000 * (2 - k * dt) / (2 + k * dt)).epsilon(1e-14));
  // and it is closer to exp(-k dt) than the explicit Euler step: error ~ (k dt)^3 / 12
  CHECK(std::abs(sys.density(1) / 1000 - std::exp(-k * dt)) < std::pow(k * dt, 3) / 12 * 1.1);
}
