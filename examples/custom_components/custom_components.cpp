// custom_components: a smoothing kernel and an equation of state written outside the library,
// checked against its concepts (sph::Kernel, sph::EquationOfState) and plugged into sph::Solver
// for a small 2D column collapse, run beside the same scene with the library's Wendland C2 and
// Tait. Building with -DSPH_SHOW_CONCEPT_ERROR adds a kernel that misses the concept, to show
// the compiler's diagnostic (quoted in docs/examples.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <numbers>
#include <sph/sph.hpp>
#include <stdexcept>

namespace {

/// Quintic spline kernel (Morris 1996, PhD thesis, Monash University; Morris, Fox & Zhu 1997,
/// J. Comput. Phys. 136:214), support radius 3 h, q = r / h, x_+ = max(x, 0):
///
///   W(r, h) = alpha_D [(3 - q)_+^5 - 6 (2 - q)_+^5 + 15 (1 - q)_+^5],
///   alpha_1 = 1 / (120 h),  alpha_2 = 7 / (478 pi h^2),  alpha_3 = 1 / (120 pi h^3),
///
/// the normalisations making the integral of W over R^D exactly 1.
template <std::floating_point S, int D>
requires sph::SupportedDimension<D>
class QuinticSpline {
 public:
  using scalar_type = S;
  static constexpr int dimension = D;

  explicit QuinticSpline(S h) : h_(h), inv_h_(S(1) / h), alpha_(normalisation(h)) {
    if (!(h > 0) || !std::isfinite(h)) throw std::invalid_argument("QuinticSpline: h must be > 0");
  }

  S h() const noexcept { return h_; }
  /// 3 h.
  S support_radius() const noexcept { return S(3) * h_; }

  /// W(r, h); exactly 0 for r >= 3 h.
  S w(S r) const noexcept {
    const S q = r * inv_h_;
    const S t3 = std::max(S(3) - q, S(0)), t2 = std::max(S(2) - q, S(0)),
            t1 = std::max(S(1) - q, S(0));
    return alpha_ * (fifth(t3) - S(6) * fifth(t2) + S(15) * fifth(t1));
  }

  /// (dW/dr) / r = alpha_D / (h^2 q) [-5 (3 - q)_+^4 + 30 (2 - q)_+^4 - 75 (1 - q)_+^4]. For
  /// q < 1 the bracket divided by q is the polynomial -120 + 120 q^2 - 50 q^3 (the constant
  /// terms cancel), finite at r = 0; for q >= 1 the (1 - q) term is 0. A select, not a branch.
  S grad_factor(S r) const noexcept {
    const S q = r * inv_h_;
    const S t3 = std::max(S(3) - q, S(0)), t2 = std::max(S(2) - q, S(0));
    const S inner = S(-120) + q * q * (S(120) - S(50) * q);
    const S outer = (S(-5) * fourth(t3) + S(30) * fourth(t2)) / std::max(q, S(1));
    return alpha_ * inv_h_ * inv_h_ * (q < S(1) ? inner : outer);
  }

 private:
  static S fourth(S x) noexcept { return (x * x) * (x * x); }
  static S fifth(S x) noexcept { return fourth(x) * x; }
  static S normalisation(S h) noexcept {
    constexpr S pi = std::numbers::pi_v<S>;
    if constexpr (D == 1) {
      return S(1) / (S(120) * h);
    } else if constexpr (D == 2) {
      return S(7) / (S(478) * pi * h * h);
    } else {
      return S(1) / (S(120) * pi * h * h * h);
    }
  }

  S h_;
  S inv_h_;
  S alpha_;
};

/// Second-order acoustic equation of state with the nonlinearity parameter B/A (Beyer 1960,
/// J. Acoust. Soc. Am. 32:719; Hamilton & Blackstock 1998, Nonlinear Acoustics, ch. 2), the
/// Taylor expansion of any barotropic law about rho0 to second order, s = (rho - rho0) / rho0:
///
///   p(rho) = rho0 c0^2 [s + (B/A) s^2 / 2],   c(rho) = sqrt(dp/drho) = c0 sqrt(1 + (B/A) s).
///
/// B/A = 0 is the linear law, B/A = gamma - 1 = 6 matches Tait (gamma = 7) to second order,
/// and water at 20 C has B/A = 5.0 (Beyer 1960).
template <std::floating_point S>
class SecondOrderAcousticEos {
 public:
  using scalar_type = S;

  SecondOrderAcousticEos(S rho0, S c0, S nonlinearity)
      : rho0_(rho0), c0_(c0), nonlinearity_(nonlinearity), stiffness_(rho0 * c0 * c0) {
    if (!(rho0 > 0) || !(c0 > 0) || !(nonlinearity >= 0) || !std::isfinite(rho0 * c0 * c0)) {
      throw std::invalid_argument("SecondOrderAcousticEos: need rho0 > 0, c0 > 0, B/A >= 0");
    }
  }

  /// p(rho) = rho0 c0^2 [s + (B/A) s^2 / 2].
  S pressure(S rho) const noexcept {
    const S s = (rho - rho0_) / rho0_;
    return stiffness_ * s * (S(1) + S(0.5) * nonlinearity_ * s);
  }

  /// c(rho) = c0 sqrt(1 + (B/A) s); 0 below s = -1 / (B/A), where the law has its minimum
  /// pressure (far outside the few percent of weakly compressible flow).
  S sound_speed(S rho) const noexcept {
    const S s = (rho - rho0_) / rho0_;
    return c0_ * std::sqrt(std::max(S(1) + nonlinearity_ * s, S(0)));
  }

  S rest_density() const noexcept { return rho0_; }

  /// Inverse of pressure() on the branch through rho0: s = 2 P / (1 + sqrt(1 + 2 (B/A) P)),
  /// P = p / (rho0 c0^2). Makes the class an sph::InvertibleEquationOfState, which
  /// sph::set_hydrostatic_densities asks for; the solver does not need it.
  S density(S p) const {
    const S scaled = p / stiffness_;
    const S root = S(1) + S(2) * nonlinearity_ * scaled;
    if (!(root >= 0)) throw std::invalid_argument("SecondOrderAcousticEos: p below the minimum");
    return rho0_ * (S(1) + S(2) * scaled / (S(1) + std::sqrt(root)));
  }

 private:
  S rho0_;
  S c0_;
  S nonlinearity_;
  S stiffness_;
};

static_assert(sph::Kernel<QuinticSpline<double, 2>>, "QuinticSpline<double, 2> is an sph::Kernel");
static_assert(sph::Kernel<QuinticSpline<float, 3>>, "QuinticSpline<float, 3> is an sph::Kernel");
static_assert(sph::EquationOfState<SecondOrderAcousticEos<double>>,
              "SecondOrderAcousticEos<double> is an sph::EquationOfState");
static_assert(sph::EquationOfState<SecondOrderAcousticEos<float>>,
              "SecondOrderAcousticEos<float> is an sph::EquationOfState");
static_assert(sph::InvertibleEquationOfState<SecondOrderAcousticEos<double>>,
              "SecondOrderAcousticEos<double> can start a scene at hydrostatic density");

#ifdef SPH_SHOW_CONCEPT_ERROR
/// Deliberately NOT a kernel, compiled only with -DSPH_SHOW_CONCEPT_ERROR to show the compiler's
/// diagnostic (docs/examples.md): the quintic spline with w() declared without const, a common
/// slip. sph::Kernel asks for members callable on a const kernel, as the solver's loops call them.
template <std::floating_point S, int D>
class QuinticSplineWithNonConstW {
 public:
  using scalar_type = S;
  static constexpr int dimension = D;
  explicit QuinticSplineWithNonConstW(S h) : kernel_(h) {}
  S h() const noexcept { return kernel_.h(); }
  S support_radius() const noexcept { return kernel_.support_radius(); }
  S w(S r) noexcept { return kernel_.w(r); }
  S grad_factor(S r) const noexcept { return kernel_.grad_factor(r); }

 private:
  QuinticSpline<S, D> kernel_;
};

static_assert(sph::Kernel<QuinticSplineWithNonConstW<double, 2>>,
              "QuinticSplineWithNonConstW<double, 2> is an sph::Kernel");
using SolverWithNonConstKernel =
    sph::Solver<double, 2, QuinticSplineWithNonConstW<double, 2>, sph::Tait<double>,
                sph::ArtificialViscosity<double>, sph::NoDensityTreatment,
                sph::Symplectic<double, 2>, sph::DynamicBoundary<double>>;
#endif

using S = double;
constexpr int D = 2;
using V = sph::Vec<S, D>;

constexpr S gravity = 9.81, rest_density = 1000;
constexpr S column_width = 0.1, column_height = 0.2, dx = 0.01;
constexpr std::array<double, 4> report_times{0.05, 0.1, 0.15, 0.2};  // [s]

/// The kernel's lattice sum dx^2 sum_b W(|r_b|) over a square lattice of spacing dx around a
/// point of it: about 1 for a normalised kernel with h of the order of dx.
template <sph::Kernel K>
S lattice_sum(const K& kernel) {
  const int reach = int(std::ceil(kernel.support_radius() / dx));
  S sum = 0;
  for (int i = -reach; i <= reach; ++i) {
    for (int j = -reach; j <= reach; ++j) {
      const S r = dx * std::hypot(S(i), S(j));
      if (r < kernel.support_radius()) sum += dx * dx * kernel.w(r);
    }
  }
  return sum;
}

/// The largest |r grad_factor(r) - dW/dr| over r in (0, support), dW/dr by central differences
/// of w, relative to the largest |dW/dr|: a check that grad_factor is the derivative of w.
template <sph::Kernel K>
S gradient_mismatch(const K& kernel) {
  const S R = kernel.support_radius(), step = 1e-6 * R;
  S largest_slope = 0, largest_mismatch = 0;
  for (int k = 1; k < 1000; ++k) {
    const S r = R * k / 1000;
    const S slope = (kernel.w(r + step) - kernel.w(r - step)) / (2 * step);
    largest_slope = std::max(largest_slope, std::abs(slope));
    largest_mismatch = std::max(largest_mismatch, std::abs(r * kernel.grad_factor(r) - slope));
  }
  return largest_mismatch / largest_slope;
}

/// The water column of docs/solver.md (section 4.1), 0.1 m x 0.2 m, collapsing in a tank
/// 0.4 m x 0.3 m with three wall layers (the quintic spline reaches 3 h = 3 dx): the largest
/// fluid x [m] at each of report_times, with the given kernel and equation of state
/// (Symplectic, artificial viscosity alpha = 0.1, XSPH epsilon = 0.5, dynamic boundaries). A
/// failure of the stability monitor is printed and the remaining fronts are 0.
template <sph::Kernel K, sph::EquationOfState E>
std::array<S, report_times.size()> collapse_fronts(const K& kernel, const E& eos, S c0) {
  using ColumnSolver = sph::Solver<S, D, K, E, sph::ArtificialViscosity<S>, sph::NoDensityTreatment,
                                   sph::Symplectic<S, D>, sph::DynamicBoundary<S>, sph::Xsph<S>>;
  sph::InitialParticles<S, D> init;
  init.fluid = sph::fill_box(sph::Box<S, D>{V(0, 0), V(column_width, column_height)}, dx);
  init.boundary = sph::tank_walls(sph::Box<S, D>{V(0, 0), V(0.4, 0.3)}, dx, 3, true);
  sph::set_hydrostatic_densities(init, eos, gravity, column_height, [](const V& p) {
    return p[0] < column_width && p[1] < column_height;
  });
  sph::SolverParameters<S, D> par;
  par.dx = dx;
  par.h = kernel.h();
  par.rho0 = rest_density;
  par.c0 = c0;
  par.gravity = V(0, -gravity);
  par.domain.lo = V(-0.05, -0.05);
  par.domain.hi = V(0.45, 0.4);
  ColumnSolver solver(
      {kernel, eos, sph::ArtificialViscosity<S>(0.1, kernel.h(), c0), sph::NoDensityTreatment{},
       sph::Symplectic<S, D>{}, sph::DynamicBoundary<S>(rest_density), sph::Xsph<S>(0.5)},
      par, init);
  std::array<S, report_times.size()> fronts{};
  for (std::size_t k = 0; k < report_times.size(); ++k) {
    if (const auto failure = solver.run_until(report_times[k], 1000000, [](const auto&) {})) {
      std::printf("  unstable: %s\n", failure->message().c_str());
      break;
    }
    const auto [first, last] = solver.fluid_range();
    for (std::size_t i = first; i < last; ++i) {
      fronts[k] = std::max(fronts[k], solver.position(i)[0]);
    }
  }
  std::printf("  %zu fluid + %zu wall particles, %ld steps to t = %.3f s\n", solver.fluid_count(),
              solver.boundary_count(), solver.counters().steps, solver.time());
  return fronts;
}

}  // namespace

int main() {
  const S c0 = 10 * std::sqrt(gravity * column_height);
  const QuinticSpline<S, D> quintic(1.0 * dx);
  const sph::WendlandC2<S, D> wendland(1.3 * dx);
  const SecondOrderAcousticEos<S> acoustic(rest_density, c0, 6.0);  // B/A = 6, like Tait's 7
  const sph::Tait<S> tait(rest_density, c0);

  const S quintic_sum = lattice_sum(quintic), quintic_mismatch = gradient_mismatch(quintic);
  std::printf(
      "QuinticSpline (h = dx, support 3 dx): lattice sum dx^2 sum_b W = %.4f, "
      "grad_factor against dW/dr: %.1e\n",
      quintic_sum, quintic_mismatch);
  std::printf(
      "WendlandC2 (h = 1.3 dx, support 2.6 dx): lattice sum dx^2 sum_b W = %.4f, "
      "grad_factor against dW/dr: %.1e\n",
      lattice_sum(wendland), gradient_mismatch(wendland));
  std::printf(
      "equations of state at rho = 1.01 rho0: p = %.1f Pa (SecondOrderAcousticEos, "
      "B/A = 6), %.1f Pa (Tait, gamma = 7)\n",
      acoustic.pressure(1.01 * rest_density), tait.pressure(1.01 * rest_density));

  std::printf("user components (QuinticSpline + SecondOrderAcousticEos):\n");
  const auto user = collapse_fronts(quintic, acoustic, c0);
  std::printf("library components (WendlandC2 + Tait):\n");
  const auto library = collapse_fronts(wendland, tait, c0);
  std::printf("  t [s]   front x [m], user   front x [m], library\n");
  for (std::size_t k = 0; k < report_times.size(); ++k) {
    std::printf("  %5.2f   %17.3f   %20.3f\n", report_times[k], user[k], library[k]);
  }
  // Exit status 1 if the user kernel is not normalised (1 %) or its gradient does not match
  // its values (1e-6), or a run did not complete.
  const bool kernel_ok = std::abs(quintic_sum - 1) < 0.01 && quintic_mismatch < 1e-6;
  const bool completed = user.back() > 0 && library.back() > 0;
  return kernel_ok && completed ? 0 : 1;
}
