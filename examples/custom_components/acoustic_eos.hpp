#pragma once
// A user-defined equation of state for sph: it models sph::InvertibleEquationOfState.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <sph/eos/concepts.hpp>
#include <stdexcept>

/// Second-order acoustic equation of state with the nonlinearity parameter B/A (Beyer 1960,
/// J. Acoust. Soc. Am. 32:719; Hamilton & Blackstock 1998, Nonlinear Acoustics, ch. 2), the
/// Taylor expansion of any barotropic law about rho0 to second order, s = (rho - rho0) / rho0:
///
///   p(rho) = rho0 c0^2 [s + (B/A) s^2 / 2],   c(rho) = sqrt(dp/drho) = c0 sqrt(1 + (B/A) s).
///
/// B/A = 0 is the linear law, B/A = gamma - 1 = 6 matches Tait (gamma = 7) to second order,
/// and water at 20 C has B/A = 5.0 (Beyer 1960).
template <std::floating_point S>
class SecondOrderAcousticEos {
 public:
  using scalar_type = S;

  SecondOrderAcousticEos(S rho0, S c0, S nonlinearity)
      : rho0_(rho0), c0_(c0), nonlinearity_(nonlinearity), stiffness_(rho0 * c0 * c0) {
    if (!(rho0 > 0) || !(c0 > 0) || !(nonlinearity >= 0) || !std::isfinite(rho0 * c0 * c0)) {
      throw std::invalid_argument("SecondOrderAcousticEos: need rho0 > 0, c0 > 0, B/A >= 0");
    }
  }

  /// p(rho) = rho0 c0^2 [s + (B/A) s^2 / 2].
  S pressure(S rho) const noexcept {
    const S s = (rho - rho0_) / rho0_;
    return stiffness_ * s * (S(1) + S(0.5) * nonlinearity_ * s);
  }

  /// c(rho) = c0 sqrt(1 + (B/A) s); 0 below s = -1 / (B/A), where the law has its minimum
  /// pressure (far outside the few percent of weakly compressible flow).
  S sound_speed(S rho) const noexcept {
    const S s = (rho - rho0_) / rho0_;
    return c0_ * std::sqrt(std::max(S(1) + nonlinearity_ * s, S(0)));
  }

  S rest_density() const noexcept { return rho0_; }

  /// Inverse of pressure() on the branch through rho0: s = 2 P / (1 + sqrt(1 + 2 (B/A) P)),
  /// P = p / (rho0 c0^2). Makes the class an sph::InvertibleEquationOfState, which
  /// sph::set_hydrostatic_densities asks for; the solver does not need it.
  S density(S p) const {
    const S scaled = p / stiffness_;
    const S root = S(1) + S(2) * nonlinearity_ * scaled;
    if (!(root >= 0)) throw std::invalid_argument("SecondOrderAcousticEos: p below the minimum");
    return rho0_ * (S(1) + S(2) * scaled / (S(1) + std::sqrt(root)));
  }

 private:
  S rho0_;
  S c0_;
  S nonlinearity_;
  S stiffness_;
};

static_assert(sph::EquationOfState<SecondOrderAcousticEos<double>>,
              "SecondOrderAcousticEos<double> is an sph::EquationOfState");
static_assert(sph::EquationOfState<SecondOrderAcousticEos<float>>,
              "SecondOrderAcousticEos<float> is an sph::EquationOfState");
static_assert(sph::InvertibleEquationOfState<SecondOrderAcousticEos<double>>,
              "SecondOrderAcousticEos<double> can start a scene at hydrostatic density");
