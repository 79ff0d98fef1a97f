#pragma once
/// \file
/// The linear equation of state for weakly compressible liquids.
#include <concepts>

#include "sph/core/error.hpp"

namespace sph {

/// Linear equation of state, the first-order expansion of any barotropic law (e.g. Tait) about
/// the rest density rho0:
///
///   p(rho) = c0^2 (rho - rho0),   c(rho) = c0.
///
/// Morris, Fox & Zhu (1997), J. Comput. Phys. 136, 214, use the variant p = c0^2 rho; the two
/// differ by a constant background pressure, which does not change the pressure gradient.
template <std::floating_point S>
class Linear {
 public:
  using scalar_type = S;  ///< Scalar type of every argument and result.

  /// Throws sph::invalid_argument naming the parameter unless rho0 and c0 are finite and > 0.
  Linear(S rho0, S c0)
      : rho0_(checked_positive("rho0", rho0)),
        c0_(checked_positive("c0", c0)),
        c0_squared_(c0 * c0),
        inv_c0_squared_(S(1) / (c0 * c0)) {}

  /// p(rho) = c0^2 (rho - rho0).
  [[nodiscard]] constexpr S pressure(S rho) const noexcept { return c0_squared_ * (rho - rho0_); }

  /// c(rho) = c0 for every density.
  [[nodiscard]] constexpr S sound_speed(S /*rho*/) const noexcept { return c0_; }

  /// Inverse of pressure(): rho(p) = rho0 + p / c0^2; throws sph::invalid_argument naming "p"
  /// unless p > -c0^2 rho0 (the density would not be positive).
  [[nodiscard]] S density(S p) const {
    detail::require(p > -c0_squared_ * rho0_, "p", p,
                    "must be > -c0^2 rho0 = " + detail::format_value(-c0_squared_ * rho0_));
    return rho0_ + p * inv_c0_squared_;
  }

  /// Rest density rho0, where p = 0.
  [[nodiscard]] constexpr S rest_density() const noexcept { return rho0_; }
  /// Reference sound speed c0.
  [[nodiscard]] constexpr S reference_sound_speed() const noexcept { return c0_; }

 private:
  static S checked_positive(const char* name, S value) {
    detail::require_positive(name, value);
    return value;
  }

  S rho0_;
  S c0_;
  S c0_squared_;
  S inv_c0_squared_;
};

}  // namespace sph
