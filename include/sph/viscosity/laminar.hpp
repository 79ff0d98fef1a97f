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

  /// The constructor's arguments by name: `LaminarViscosity<S>({.nu0 = 1e-6, .h = h})`.
  struct Parameters {
    S nu0 = S(1e-6);  ///< kinematic viscosity [m^2/s], >= 0 (water: 1e-6)
    S h = 0;          ///< smoothing length [m]
  };

  /// Throws sph::invalid_argument naming the parameter unless nu0 >= 0 and h > 0, both finite.
  explicit LaminarViscosity(const Parameters& p) : nu0_(p.nu0), h_(p.h), eta2_(pair_eta2(p.h)) {
    detail::require(std::isfinite(p.nu0) && p.nu0 >= 0, "nu0", p.nu0, "must be finite and >= 0");
    detail::require_positive("h", p.h);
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
