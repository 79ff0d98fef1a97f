#pragma once
/// \file
/// The ParticleShifting concept: a displacement added to each fluid particle's position after
/// every step, so that particles stay evenly spaced (Xu, Stansby & Laurence 2009; Lind, Xu,
/// Stansby & Rogers 2012).
///
/// A shifting law is pointwise physics: the solver's fluid pass sums, for each fluid particle a
/// over all its neighbours b (fluid, boundary, mirror ghosts), the concentration gradient and
/// the divergence of position (ShiftSums) at every rate evaluation; at the end of each step the
/// law turns the sums of the step's last evaluation, the particle's speed and the step's dt
/// into the displacement.
#include <concepts>
#include <sph/core/types.hpp>

namespace sph {

/// What the fluid pass sums for one fluid particle a, with V_b = m_b / rho_b and
/// grad_a W_ab = r_ab (dW/dr) / r:
/// - grad_c = sum_b V_b grad_a W_ab, the gradient of the particle concentration C (Lind et
///   al. 2012, Eq. 23 of the DualSPHysics guide); zero in an even lattice with full support;
/// - div_r = -sum_b V_b r_ab . grad_a W_ab, the divergence of position (Lee et al. 2008): D
///   with full kernel support, about half of it at a free surface.
template <std::floating_point S, int D>
struct ShiftSums {
  Vec<S, D> grad_c = Vec<S, D>::Zero();  ///< concentration gradient [1/m]
  S div_r = 0;                           ///< divergence of position (dimensionless)
};

/// A shifting law in D dimensions whose sums the fluid pass computes: displacement(sums,
/// speed, dt) is the displacement of a fluid particle with these sums, moving at |v_a| = speed,
/// after a step of dt; h() the smoothing length it was built with (checked against the
/// solver's).
template <class T, int D>
concept ShiftingLaw = std::floating_point<typename T::scalar_type> &&(T::dimension == D) &&
                      requires(const T& t, const ShiftSums<typename T::scalar_type, D>& sums,
                               typename T::scalar_type s) {
  { t.displacement(sums, s, s) } -> std::same_as<Vec<typename T::scalar_type, D>>;
  { t.h() } -> std::convertible_to<typename T::scalar_type>;
};

/// A particle-shifting component: the trait enabled (false: positions are what the integrator
/// made them) and a name; when enabled, a ShiftingLaw in D dimensions.
template <class T, int D>
concept ParticleShifting = requires {
  { T::enabled } -> std::convertible_to<bool>;
  { T::name } -> std::convertible_to<const char*>;
}
&&(!T::enabled || ShiftingLaw<T, D>);

}  // namespace sph
