#pragma once
/// \file
/// The XSPH transport correction.
#include <concepts>
#include <sph/core/error.hpp>
#include <sph/transport/concepts.hpp>

namespace sph {

/// XSPH correction (Monaghan 1989): V_a = v_a + eps sum_b (m_b / rho_ab) (v_b - v_a) W_ab,
/// rho_ab = (rho_a + rho_b) / 2 the mean density, over fluid neighbours; eps = 0.5 in SPHysics.
template <std::floating_point S>
class Xsph {
 public:
  using scalar_type = S;                       ///< Scalar type of every term.
  static constexpr bool enabled = true;        ///< The fluid pass computes the XSPH sum.
  static constexpr const char* name = "xsph";  ///< Short name of the component.
  /// epsilon in [0, 1].
  explicit Xsph(S epsilon = S(0.5)) : epsilon_(epsilon) {
    detail::require_in_range("xsph epsilon", epsilon, S(0), S(1));
  }
  /// The coefficient eps.
  S epsilon() const { return epsilon_; }

  /// W_ab / rho_ab: the weight of v_b - v_a in the sum, divided by m_b.
  S pair_weight(S w_ab, S rho_a, S rho_b) const { return w_ab * 2 / (rho_a + rho_b); }
  /// V_a along one axis, from v_a along it and sum = sum_b (v_b - v_a) W_ab / rho_ab along it
  /// (the sum without m_b; every particle has mass m_b = mass).
  S drift(S v, S mass, S sum) const { return v + epsilon_ * mass * sum; }

 private:
  S epsilon_;
};

}  // namespace sph
