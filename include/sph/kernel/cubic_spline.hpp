#pragma once
/// \file
/// The M4 cubic B-spline kernel.
#include <algorithm>
#include <concepts>
#include <numbers>

#include "sph/core/types.hpp"
#include "sph/kernel/concepts.hpp"

namespace sph {

/// Cubic B-spline (M4) kernel of Monaghan & Lattanzio (1985), A&A 149, 135, Eq. (4):
///
///   W(r, h) = alpha_D * { 1 - 3/2 q^2 + 3/4 q^3   for 0 <= q <= 1,
///                         1/4 (2 - q)^3            for 1 <= q <= 2,
///                         0                        for q >= 2 },     q = r / h,
///
/// alpha_1 = 2 / (3 h), alpha_2 = 10 / (7 pi h^2), alpha_3 = 1 / (pi h^3); support radius 2 h.
/// Evaluated branch-free as alpha_D [1/4 (2 - q)_+^3 - (1 - q)_+^3] with x_+ = max(x, 0).
template <std::floating_point S, int D>
requires SupportedDimension<D>
class CubicSpline {
 public:
  using scalar_type = S;               ///< Scalar type of every argument and result.
  static constexpr int dimension = D;  ///< Spatial dimension (1, 2 or 3).
  /// Support radius in units of h.
  static constexpr S kappa = 2;

  /// Throws sph::invalid_argument naming "h" unless h is finite and > 0.
  explicit CubicSpline(S h)
      : h_(detail::checked_smoothing_length(h)),
        inv_h_(S(1) / h),
        support_(kappa * h),
        alpha_(normalisation(inv_h_)),
        grad_scale_(alpha_ * inv_h_ * inv_h_) {}

  /// Smoothing length h.
  [[nodiscard]] constexpr S h() const noexcept { return h_; }
  /// Support radius 2 h.
  [[nodiscard]] constexpr S support_radius() const noexcept { return support_; }

  /// W(r, h); exactly 0 for r >= 2 h.
  [[nodiscard]] constexpr S w(S r) const noexcept {
    const S outer = std::max(support_ - r, S(0)) * inv_h_;  // (2 - q)_+
    const S inner = std::max(h_ - r, S(0)) * inv_h_;        // (1 - q)_+
    return alpha_ * (S(0.25) * outer * outer * outer - inner * inner * inner);
  }

  /// (dW/dr) / r = alpha_D / h^2 * { -3 + 9/4 q for q < 1; -3/4 (2 - q)^2 / q for q >= 1 };
  /// equals -3 alpha_D / h^2 at r = 0 and exactly 0 for r >= 2 h.
  [[nodiscard]] constexpr S grad_factor(S r) const noexcept {
    const S q = r * inv_h_;
    const S outer = std::max(support_ - r, S(0)) * inv_h_;
    const S inside = S(2.25) * q - S(3);
    const S outside = S(-0.75) * outer * outer / std::max(q, S(1));
    return grad_scale_ * (r < h_ ? inside : outside);
  }

 private:
  static constexpr S normalisation(S inv_h) noexcept {
    constexpr S pi = std::numbers::pi_v<S>;
    if constexpr (D == 1) {
      return S(2) / S(3) * inv_h;
    } else if constexpr (D == 2) {
      return S(10) / (S(7) * pi) * inv_h * inv_h;
    } else {
      return inv_h * inv_h * inv_h / pi;
    }
  }

  S h_;
  S inv_h_;
  S support_;
  S alpha_;
  S grad_scale_;
};

}  // namespace sph
