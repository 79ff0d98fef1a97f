#pragma once
// A user-defined smoothing kernel for sph: it models sph::Kernel without touching the library.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <numbers>
#include <sph/kernel/concepts.hpp>
#include <stdexcept>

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

static_assert(sph::Kernel<QuinticSpline<double, 2>>, "QuinticSpline<double, 2> is an sph::Kernel");
static_assert(sph::Kernel<QuinticSpline<float, 3>>, "QuinticSpline<float, 3> is an sph::Kernel");
