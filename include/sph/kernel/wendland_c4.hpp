#pragma once
/// \file
/// The Wendland C4 kernel.
#include <algorithm>
#include <concepts>
#include <numbers>

#include "sph/core/types.hpp"
#include "sph/kernel/concepts.hpp"

namespace sph {

/// Wendland C4 kernel (Wendland 1995, Adv. Comput. Math. 4, 389; Dehnen & Aly 2012, MNRAS 425,
/// 1068, Table 1), support radius 2 h, q = r / h:
///
///   D = 2, 3:  W(r, h) = alpha_D (1 - q/2)_+^6 (35/12 q^2 + 3 q + 1),
///              alpha_2 = 9 / (4 pi h^2), alpha_3 = 495 / (256 pi h^3);
///   D = 1:     W(r, h) = alpha_1 (1 - q/2)_+^5 (2 q^2 + 5/2 q + 1),  alpha_1 = 3 / (4 h),
///
/// with x_+ = max(x, 0). Smoother and wider than Wendland C2; suits runs with many neighbours.
template <std::floating_point S, int D>
requires SupportedDimension<D>
class WendlandC4 {
 public:
  using scalar_type = S;               ///< Scalar type of every argument and result.
  static constexpr int dimension = D;  ///< Spatial dimension (1, 2 or 3).
  /// Support radius in units of h.
  static constexpr S kappa = 2;

  /// Throws sph::invalid_argument naming "h" unless h is finite and > 0.
  explicit WendlandC4(S h)
      : h_(detail::checked_smoothing_length(h)),
        inv_h_(S(1) / h),
        support_(kappa * h),
        inv_support_(S(1) / support_),
        alpha_(normalisation(inv_h_)),
        grad_scale_((D == 1 ? S(-3.5) : S(-7) / S(3)) * alpha_ * inv_h_ * inv_h_) {}

  /// Smoothing length h.
  [[nodiscard]] constexpr S h() const noexcept { return h_; }
  /// Support radius 2 h.
  [[nodiscard]] constexpr S support_radius() const noexcept { return support_; }

  /// W(r, h); exactly 0 for r >= 2 h.
  [[nodiscard]] constexpr S w(S r) const noexcept {
    const S q = std::min(r * inv_h_, kappa);
    const S t = std::max(support_ - r, S(0)) * inv_support_;  // (1 - q/2)_+
    const S t2 = t * t;
    if constexpr (D == 1) {
      return alpha_ * t2 * t2 * t * ((S(2) * q + S(2.5)) * q + S(1));
    } else {
      return alpha_ * t2 * t2 * t2 * ((S(35) / S(12) * q + S(3)) * q + S(1));
    }
  }

  /// (dW/dr) / r = -7/3 alpha_D (1 - q/2)_+^5 (5 q + 2) / h^2 for D = 2, 3 and
  /// -7/2 alpha_1 (1 - q/2)_+^4 (2 q + 1) / h^2 for D = 1; finite at r = 0, exactly 0 for r >= 2 h.
  [[nodiscard]] constexpr S grad_factor(S r) const noexcept {
    const S q = std::min(r * inv_h_, kappa);
    const S t = std::max(support_ - r, S(0)) * inv_support_;
    const S t2 = t * t;
    if constexpr (D == 1) {
      return grad_scale_ * t2 * t2 * (S(2) * q + S(1));
    } else {
      return grad_scale_ * t2 * t2 * t * (S(5) * q + S(2));
    }
  }

 private:
  static constexpr S normalisation(S inv_h) noexcept {
    constexpr S pi = std::numbers::pi_v<S>;
    if constexpr (D == 1) {
      return S(3) / S(4) * inv_h;
    } else if constexpr (D == 2) {
      return S(9) / (S(4) * pi) * inv_h * inv_h;
    } else {
      return S(495) / (S(256) * pi) * inv_h * inv_h * inv_h;
    }
  }

  S h_;
  S inv_h_;
  S support_;
  S inv_support_;
  S alpha_;
  S grad_scale_;
};

}  // namespace sph
