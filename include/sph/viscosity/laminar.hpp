#pragma once
/// \file
/// The laminar viscosity of Lo & Shao (2002).
#include <concepts>
#include <sph/core/error.hpp>
#include <sph/viscosity/concepts.hpp>

namespace sph {

/// Laminar viscosity in the form of Lo & Shao (2002) (Morris et al. 1997), the seed paper's
/// Eq. (12): (nu0 lap v)_a = sum_b m_b 4 nu0 (r_ab . grad_a W_ab) / ((rho_a + rho_b)(r_ab^2 +
/// eta^2)) v_ab, eta^2 = 0.01 h^2. nu0 = 1e-6 m^2/s for water.
template <std::floating_point S>
class LaminarViscosity {
 public:
  using scalar_type = S;                          ///< Scalar type of every term.
  static constexpr bool has_pi = false;           ///< No term in the pressure part.
  static constexpr bool has_lambda = true;        ///< Adds lambda_ab v_ab to the acceleration.
  static constexpr bool uses_sps = false;         ///< No sub-particle-scale stress.
  static constexpr const char* name = "laminar";  ///< Short name of the component.

  /// nu0 >= 0 kinematic viscosity [m^2/s]; h smoothing length.
  LaminarViscosity(S nu0, S h) : nu0_(nu0), h_(h), eta2_(pair_eta2(h)) {
    detail::require(std::isfinite(nu0) && nu0 >= 0, "nu0", nu0, "must be finite and >= 0");
    detail::require_positive("h", h);
  }

  /// The smoothing length h it was built with.
  S h() const { return h_; }
  /// nu0: the solver adds the viscous time-step limit 0.125 h^2 / nu0 when it is > 0.
  S kinematic_viscosity() const { return nu0_; }

  /// {0, lambda_ab} with lambda_ab = 4 nu0 (r_ab . grad_a W_ab) / ((rho_a + rho_b)(r_ab^2 +
  /// eta^2)) for the pair p.
  ViscousTerms<S> terms(const PairState<S>& p) const {
    return {S(0), 4 * nu0_ * p.fac * p.r2 / ((p.rho_a + p.rho_b) * (p.r2 + eta2_))};
  }

 private:
  S nu0_, h_, eta2_;
};

}  // namespace sph
