// custom_components: components written outside the library, one per family, each checked
// against its concept and plugged into sph::Solver without a change to the library: a smoothing
// kernel (quintic_spline.hpp), an equation of state (acoustic_eos.hpp), a density filter
// (bulk_shepard_filter.hpp), a transport correction (volume_xsph.hpp) and a boundary treatment
// (capped_wall.hpp). A small 2D column collapse runs with the user kernel and EOS, with the
// library's Wendland C2 and Tait, and with the library's kernel and EOS but the user filter,
// transport and walls. Building with -DSPH_SHOW_CONCEPT_ERROR adds a kernel that misses the
// concept, to show the compiler's diagnostic (quoted in docs/examples.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <sph/sph.hpp>
#include <stdexcept>

#include "acoustic_eos.hpp"
#include "bulk_shepard_filter.hpp"
#include "capped_wall.hpp"
#include "quintic_spline.hpp"
#include "volume_xsph.hpp"

namespace {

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
/// fluid x [m] at each of report_times, with the given kernel, equation of state, density
/// treatment, boundary and transport (Symplectic, artificial viscosity alpha = 0.1). A failure
/// of the stability monitor is printed and the remaining fronts are 0.
template <sph::Kernel K, sph::EquationOfState E, class Density = sph::NoDensityTreatment,
          class Boundary = sph::DynamicBoundary<S>, class Transport = sph::Xsph<S>>
std::array<S, report_times.size()> collapse_fronts(const K& kernel, const E& eos, S c0,
                                                   Density density = {},
                                                   Boundary boundary = Boundary(rest_density),
                                                   Transport transport = Transport(0.5)) {
  using ColumnSolver = sph::Solver<S, D, K, E, sph::ArtificialViscosity<S>, Density,
                                   sph::Symplectic<S, D>, Boundary, Transport>;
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
      {kernel, eos, sph::ArtificialViscosity<S>({.alpha = 0.1, .h = kernel.h(), .c0 = c0}), density,
       sph::Symplectic<S, D>{}, boundary, transport},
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
  S lowest = rest_density;
  const auto [first, last] = solver.fluid_range();
  for (std::size_t i = first; i < last; ++i) lowest = std::min(lowest, solver.density(i));
  std::printf(
      "  %zu fluid + %zu wall particles, %ld steps to t = %.3f s, %ld filter applications (%ld "
      "particle densities kept), lowest fluid density %.1f kg/m^3\n",
      solver.fluid_count(), solver.boundary_count(), solver.counters().steps, solver.time(),
      solver.counters().filter_applications, solver.counters().mls_fallbacks, lowest);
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
  std::printf(
      "library kernel and EOS with the user filter (Shepard where the kernel sum >= 0.9, every 30 "
      "steps), "
      "transport (volume XSPH) and walls (capped at rho0 (1 + 0.3)):\n");
  const auto plugged = collapse_fronts(wendland, tait, c0, BulkShepardFilter(30, 0.9),
                                       CappedWall<S>(rest_density, 0.3), VolumeXsph<S>(0.5));
  std::printf("  t [s]   front x [m]: user kernel+EOS   library   user filter+transport+walls\n");
  for (std::size_t k = 0; k < report_times.size(); ++k) {
    std::printf("  %5.2f   %28.3f   %7.3f   %27.3f\n", report_times[k], user[k], library[k],
                plugged[k]);
  }
  // Exit status 1 if the user kernel is not normalised (1 %) or its gradient does not match
  // its values (1e-6), or one of the three runs did not complete.
  const bool kernel_ok = std::abs(quintic_sum - 1) < 0.01 && quintic_mismatch < 1e-6;
  const bool completed = user.back() > 0 && library.back() > 0 && plugged.back() > 0;
  return kernel_ok && completed ? 0 : 1;
}
