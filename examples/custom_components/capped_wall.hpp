#pragma once
// A user-defined boundary treatment for sph: it models sph::BoundaryTreatment (with a density
// rate), and the solver's boundary pass sums it without any change to the library.
#include <algorithm>
#include <concepts>
#include <sph/boundary/concepts.hpp>
#include <sph/core/error.hpp>

/// Dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007, Comput. Mater. Contin.
/// 5:173): fixed particles that evolve density by the continuity equation with v_a = 0,
///
///   d rho_a / dt = sum_b m_b (v_a - v_b) . grad_a W_ab,
///
/// kept within [rho0, rho0 (1 + cap)]: never below rho0, as DualSPHysics does (a wall that
/// pulls absorbs fluid), and never above the compression a fluid particle may reach under the
/// stability monitor's density band, so that a wall loaded by an impact cannot push back harder
/// than the water next to it could.
template <std::floating_point S>
class CappedWall {
 public:
  using scalar_type = S;
  static constexpr bool evolves_density = true;
  static constexpr const char* name = "capped wall";

  /// rho0 > 0 rest density; cap in (0, 1].
  CappedWall(S rho0, S cap) : rho0_(rho0), cap_(cap) {
    sph::require_positive("capped wall rho0", rho0);
    sph::require(cap > 0 && cap <= 1, "capped wall cap", cap, "must be in (0, 1]");
  }
  /// rho0: the solver checks it against its own.
  S rest_density() const { return rho0_; }
  /// Continuity for a particle that does not move.
  S density_rate(const sph::BoundaryPair<S>& p) const { return p.fac * p.vr; }
  /// rho clamped to [rho0, rho0 (1 + cap)].
  S admissible_density(S rho) const { return std::clamp(rho, rho0_, rho0_ * (1 + cap_)); }

 private:
  S rho0_, cap_;
};

static_assert(sph::BoundaryTreatment<CappedWall<double>>,
              "CappedWall is an sph::BoundaryTreatment");
