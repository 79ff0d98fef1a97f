#pragma once
/// \file
/// Fickian particle shifting with a free-surface correction.
#include <algorithm>
#include <concepts>
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>
#include <sph/shifting/concepts.hpp>
#include <string>

namespace sph {

/// The parameters of FickianShifting.
template <std::floating_point S>
struct FickianShiftingParameters {
  S h = 0;            ///< smoothing length [m], > 0
  S coefficient = 2;  ///< A in [1, 6] (Skillen et al. 2013 propose [1, 6], 2 by default)
  /// A_FST, the divergence of position below which a particle is at the free surface and is
  /// not shifted; in (0, D); < 0 means the usual 1.5 in 2D, 2.75 in 3D (DualSPHysics guide).
  S surface_threshold = -1;
};

/// Fickian shifting (Lind, Xu, Stansby & Rogers 2012, J. Comput. Phys. 231:1499): particles
/// diffuse down the gradient of their concentration, dr_a = -A h |v_a| dt grad C_a, with the
/// coefficient D = A h |v_a| dt of Skillen, Lind, Stansby & Rogers (2013, Comput. Methods Appl.
/// Mech. Engrg. 265:163) and grad C_a = sum_b V_b grad_a W_ab over every neighbour (fluid,
/// walls, mirror ghosts, so that a wall looks like more fluid). At a free surface the kernel
/// support is cut and grad C points into the fluid: shifting there would spray particles off
/// the surface. The free-surface correction of DualSPHysics (Mokos 2013) scales the
/// displacement by f = clamp((div r - A_FST) / (D - A_FST), 0, 1): zero at and above the
/// surface (div r <= A_FST), full in the bulk (div r >= D, the value with full support), a
/// linear ramp in between. WCSPH practice (DualSPHysics): velocity and density are not
/// corrected for the shift.
template <std::floating_point S, int D>
class FickianShifting {
 public:
  using scalar_type = S;                          ///< Scalar type of every term.
  static constexpr int dimension = D;             ///< Spatial dimension.
  static constexpr bool enabled = true;           ///< The solver sums and shifts.
  static constexpr const char* name = "fickian";  ///< Short name of the component.

  /// Checks every parameter against its range (throws sph::invalid_argument naming it).
  explicit FickianShifting(const FickianShiftingParameters<S>& p)
      : h_(p.h),
        a_(p.coefficient),
        surface_(p.surface_threshold < 0 ? (D == 2 ? S(1.5) : S(2.75)) : p.surface_threshold) {
    detail::require_positive("shifting h", p.h);
    detail::require_in_range("shifting coefficient A", p.coefficient, S(0), S(6));
    detail::require(
        p.surface_threshold < 0 || (p.surface_threshold > 0 && p.surface_threshold < S(D)),
        "shifting surface_threshold", p.surface_threshold,
        "must be in (0, " + std::to_string(D) + ") (or < 0 for the default)");
  }

  /// The smoothing length h.
  S h() const { return h_; }
  /// The coefficient A.
  S coefficient() const { return a_; }
  /// The free-surface threshold A_FST.
  S surface_threshold() const { return surface_; }

  /// The free-surface factor f of a particle whose divergence of position is div_r.
  S surface_factor(S div_r) const {
    return std::clamp((div_r - surface_) / (S(D) - surface_), S(0), S(1));
  }

  /// dr_a = -f A h |v_a| dt grad C_a.
  Vec<S, D> displacement(const ShiftSums<S, D>& sums, S speed, S dt) const {
    return (-surface_factor(sums.div_r) * a_ * h_ * speed * dt) * sums.grad_c;
  }

 private:
  S h_, a_, surface_;
};

}  // namespace sph
