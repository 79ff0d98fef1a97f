#pragma once
/// \file
/// Laminar viscosity plus the Sub-Particle-Scale turbulence closure of Gotoh et al. (2001).
#include <cmath>
#include <concepts>
#include <sph/core/error.hpp>
#include <sph/viscosity/laminar.hpp>

namespace sph {

/// Laminar viscosity plus Sub-Particle-Scale turbulence (Gotoh et al. 2001; Dalrymple & Rogers
/// 2006), the seed paper's Eq. (13). The laminar part is LaminarViscosity; the SPS stress is the
/// eddy-viscosity closure, with Favre averaging,
///
///   tau_ij / rho = nu_t (2 S_ij - 2/3 S_kk delta_ij) - 2/3 C_I dl^2 |S|^2 delta_ij,
///   nu_t = (C_s dl)^2 |S|, |S| = sqrt(2 S_ij S_ij),
///
/// with Smagorinsky C_s = 0.12, C_I = 0.0066 and dl the particle spacing.
template <std::floating_point S>
class LaminarSpsViscosity {
 public:
  using scalar_type = S;                    ///< Scalar type of every term.
  static constexpr bool has_pi = false;     ///< No term in the pressure part.
  static constexpr bool has_lambda = true;  ///< Adds the laminar lambda_ab v_ab.
  static constexpr bool uses_sps = true;  ///< The solver computes the SPS stress with sps_stress().
  static constexpr const char* name = "laminar+sps";  ///< Short name of the component.

  /// The constructor's arguments by name:
  /// `LaminarSpsViscosity<S>({.nu0 = 1e-6, .h = h, .dl = dx})`.
  struct Parameters {
    S nu0 = S(1e-6);   ///< kinematic viscosity [m^2/s], >= 0
    S h = 0;           ///< smoothing length [m]
    S dl = 0;          ///< particle spacing [m], > 0
    S cs = S(0.12);    ///< Smagorinsky constant C_s, in [0, 1]
    S ci = S(0.0066);  ///< isotropic coefficient C_I, in [0, 1]
  };

  /// Throws sph::invalid_argument naming the parameter unless each is in its range.
  explicit LaminarSpsViscosity(const Parameters& p)
      : laminar_({.nu0 = p.nu0, .h = p.h}),
        dl_(p.dl),
        cs_dl2_((p.cs * p.dl) * (p.cs * p.dl)),
        ci_dl2_(p.ci * p.dl * p.dl) {
    detail::require_positive("dl", p.dl);
    detail::require_in_range("cs", p.cs, S(0), S(1));
    detail::require_in_range("ci", p.ci, S(0), S(1));
  }

  /// The smoothing length h it was built with.
  S h() const { return laminar_.h(); }
  /// The particle spacing dl of the SPS closure.
  S spacing() const { return dl_; }
  /// nu0 of the laminar part (the eddy viscosity does not enter the time step).
  S kinematic_viscosity() const { return laminar_.kinematic_viscosity(); }

  /// The laminar terms of LaminarViscosity for the pair p.
  ViscousTerms<S> terms(const PairState<S>& p) const { return laminar_.terms(p); }

  /// tau = rho (nu_t (2 S - 2/3 tr(S) I) - 2/3 C_I dl^2 |S|^2 I) from the strain rate S.
  template <int D>
  Mat<S, D> sps_stress(const Mat<S, D>& strain, S rho) const {
    const S s2 = 2 * strain.squaredNorm();
    const S nu_t = cs_dl2_ * std::sqrt(s2);
    const S iso = -S(2) / 3 * (nu_t * strain.trace() + ci_dl2_ * s2);
    Mat<S, D> tau = 2 * nu_t * strain;
    tau.diagonal().array() += iso;
    return rho * tau;
  }

 private:
  LaminarViscosity<S> laminar_;
  S dl_, cs_dl2_, ci_dl2_;
};

}  // namespace sph
