#pragma once
/// \file
/// The TransportCorrection concept: the velocity V_a that moves a particle (the seed paper's
/// Eq. 14, dr_a/dt = V_a).
///
/// A transport term is pointwise physics: pair_weight gives the weight of neighbour b in the
/// correction sum of a, the fluid pass sums weight * (v_b - v_a) over fluid neighbours, and
/// drift turns v_a and that sum (times the particle mass) into V_a.
#include <concepts>

namespace sph {

/// A transport correction whose sum the fluid pass computes: pair_weight(w_ab, rho_a, rho_b) is
/// the weight of v_b - v_a in the sum (divided by m_b), drift(v, m, sum) the component of V_a
/// for the component v of v_a and that sum.
template <class T>
concept TransportTerm = std::floating_point<typename T::scalar_type> &&
    requires(const T& t, typename T::scalar_type s) {
  { t.pair_weight(s, s, s) } -> std::same_as<typename T::scalar_type>;
  { t.drift(s, s, s) } -> std::same_as<typename T::scalar_type>;
};

/// A transport correction: the trait enabled (false: particles move with their own velocity,
/// V_a = v_a) and a name; when enabled, a TransportTerm.
template <class T>
concept TransportCorrection = requires {
  { T::enabled } -> std::convertible_to<bool>;
  { T::name } -> std::convertible_to<const char*>;
}
&&(!T::enabled || TransportTerm<T>);

}  // namespace sph
