#pragma once
/// \file
/// Dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007).
#include <algorithm>
#include <concepts>
#include <sph/boundary/concepts.hpp>
#include <sph/core/error.hpp>

namespace sph {

/// Dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007), the SPHysics default:
/// fixed particles in layers that evolve their density by the continuity equation (Eq. 6)
/// from their fluid neighbours and get their pressure from the equation of state, so that
/// fluid approaching a wall meets a rising pressure. With clamp_suction a boundary density
/// never falls below rho0 (as in DualSPHysics, "to avoid fluid particles being absorbed by
/// boundary ones"): walls push but never pull, and a wall that fluid has left stays at rho0
/// instead of drifting towards zero or below, where the next impact would pass through it.
template <std::floating_point S>
class DynamicBoundary {
 public:
  using scalar_type = S;                          ///< Scalar type of densities.
  static constexpr bool evolves_density = true;   ///< Boundary densities follow Eq. 6.
  static constexpr const char* name = "dynamic";  ///< Short name of the component.

  /// rho0 > 0 rest density; clamp_suction: keep boundary densities at max(rho, rho0).
  explicit DynamicBoundary(S rho0, bool clamp_suction = true)
      : rho0_(rho0), clamp_suction_(clamp_suction) {
    detail::require_positive("rho0", rho0);
  }

  /// The rest density rho0 it was built with.
  S rest_density() const { return rho0_; }
  /// Continuity (Eq. 6) for a particle that does not move: m_b v_ab . grad_a W_ab / m_b.
  S density_rate(const BoundaryPair<S>& p) const { return p.fac * p.vr; }

  /// The density a boundary particle keeps when an update gives it rho.
  S admissible_density(S rho) const { return clamp_suction_ ? std::max(rho, rho0_) : rho; }

 private:
  S rho0_;
  bool clamp_suction_;
};

}  // namespace sph
