#pragma once
/// \file
/// The smoothing-kernel interface: the sph::Kernel concept and kernel evaluation from a distance
/// vector.
#include <concepts>
#include <type_traits>

#include "sph/core/error.hpp"
#include "sph/core/types.hpp"

namespace sph {

/// A radially symmetric SPH smoothing kernel W(r, h) with compact support.
///
/// A model of Kernel provides, for `const K& k` and a distance `S r >= 0`:
/// - `K::scalar_type`: the floating-point type S of every argument and result;
/// - `K::dimension`: the spatial dimension D (1, 2 or 3) as a constant expression of type int;
/// - `k.h()`: the smoothing length h;
/// - `k.support_radius()`: the support radius kappa * h; W(r) = 0 for r >= kappa * h;
/// - `k.w(r)`: the kernel value W(r, h), normalised so that the integral of W over R^D is 1;
/// - `k.grad_factor(r)`: (dW/dr) / r, so that grad_a W_ab = r_ab * grad_factor(|r_ab|) with
///   r_ab = r_a - r_b. It must be finite at r = 0 (it tends to W''(0) there).
///
/// Every result has type S exactly, so no precision is lost or gained silently.
template <class K>
concept Kernel = requires {
  typename K::scalar_type;
}
&&std::floating_point<typename K::scalar_type>&& requires {
  { &K::dimension } -> std::same_as<const int*>;  // a static const int member
}
&&requires { typename std::integral_constant<int, K::dimension>; }
&&SupportedDimension<K::dimension>&& requires(const K& k, typename K::scalar_type r) {
  { k.h() } -> std::same_as<typename K::scalar_type>;
  { k.support_radius() } -> std::same_as<typename K::scalar_type>;
  { k.w(r) } -> std::same_as<typename K::scalar_type>;
  { k.grad_factor(r) } -> std::same_as<typename K::scalar_type>;
};

namespace detail {

/// Returns h after checking that the smoothing length is finite and > 0 (throws naming "h").
template <std::floating_point S>
[[nodiscard]] S checked_smoothing_length(S h) {
  require_positive("h", h);
  return h;
}

}  // namespace detail

/// W(|r_ab|, h) for the distance vector r_ab = r_a - r_b; exactly 0 for |r_ab| >= kappa * h.
template <Kernel K>
[[nodiscard]] typename K::scalar_type value(const K& kernel,
                                            const Vec<typename K::scalar_type, K::dimension>& rij) {
  using S = typename K::scalar_type;
  const S r = rij.norm();
  return r < kernel.support_radius() ? kernel.w(r) : S(0);
}

/// grad_a W_ab = r_ab * (dW/dr)(|r_ab|) / |r_ab| for r_ab = r_a - r_b; exactly 0 for
/// |r_ab| >= kappa * h and at r_ab = 0.
template <Kernel K>
[[nodiscard]] Vec<typename K::scalar_type, K::dimension> gradient(
    const K& kernel, const Vec<typename K::scalar_type, K::dimension>& rij) {
  using S = typename K::scalar_type;
  const S r = rij.norm();
  const S factor = r < kernel.support_radius() ? kernel.grad_factor(r) : S(0);
  return rij * factor;
}

}  // namespace sph
