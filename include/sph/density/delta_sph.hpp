#pragma once
/// \file
/// The delta-SPH density diffusion term.
#include <concepts>
#include <sph/core/error.hpp>
#include <sph/density/concepts.hpp>

namespace sph {

/// delta-SPH density diffusion (Molteni & Colagrossi 2009) with the hydrostatic correction of
/// Fourtakas et al. (2019), as DualSPHysics uses it:
///
///   D_a += delta h c0 sum_b psi_ab (r_ab . grad_a W_ab) / (r_ab^2 + eta^2) m_b/rho_b,
///   psi_ab = 2 ((rho_a - rho_b) - (rho_a^H - rho_b^H)),  rho_a^H - rho_b^H = -rho0 g (z_a -
///   z_b)/c0^2,
///
/// (the linearised hydrostatic density difference), between fluid particles only; delta = 0.1
/// is the usual value.
template <std::floating_point S>
class DeltaSph {
 public:
  using scalar_type = S;                            ///< Scalar type of every term.
  static constexpr bool reinitialises = false;      ///< Not a filter.
  static constexpr bool diffuses = true;            ///< Adds a term to the continuity equation.
  static constexpr const char* name = "delta-sph";  ///< Short name of the component.

  /// The constructor's arguments by name:
  /// `DeltaSph<S>({.delta = 0.1, .h = h, .c0 = c0, .rho0 = 1000, .g = 9.81})`.
  struct Parameters {
    S delta = S(0.1);  ///< delta in [0, 1]
    S h = 0;           ///< smoothing length [m]
    S c0 = 0;          ///< reference sound speed [m/s]
    S rho0 = 1000;     ///< rest density [kg/m^3]
    S g = 0;           ///< magnitude of gravity along -z [m/s^2], >= 0 (0 without gravity)
  };

  /// Throws sph::invalid_argument naming the parameter unless each is in its range.
  explicit DeltaSph(const Parameters& p)
      : coef_(p.delta * p.h * p.c0),
        h_(p.h),
        c0_(p.c0),
        rho0_(p.rho0),
        g_(p.g),
        eta2_(pair_eta2(p.h)),
        hydro_(p.rho0 * p.g / (p.c0 * p.c0)) {
    detail::require_in_range("delta", p.delta, S(0), S(1));
    detail::require_positive("h", p.h);
    detail::require_positive("c0", p.c0);
    detail::require_positive("rho0", p.rho0);
    detail::require(std::isfinite(p.g) && p.g >= 0, "g", p.g, "must be finite and >= 0");
  }

  /// The smoothing length h it was built with.
  S h() const { return h_; }
  /// The reference sound speed c0 it was built with.
  S reference_sound_speed() const { return c0_; }
  /// The rest density rho0 it was built with.
  S rest_density() const { return rho0_; }
  /// The magnitude g of gravity along -z it was built with.
  S gravity() const { return g_; }

  /// The contribution of b to d rho_a/dt, divided by m_b, for the pair p.
  S rate(const DiffusionPair<S>& p) const {
    const S psi = 2 * ((p.rho_a - p.rho_b) + hydro_ * p.dz);
    return coef_ * psi * p.fac * p.r2 / ((p.r2 + eta2_) * p.rho_b);
  }

 private:
  S coef_, h_, c0_, rho0_, g_, eta2_, hydro_;
};

}  // namespace sph
