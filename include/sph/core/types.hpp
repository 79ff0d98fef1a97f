#pragma once
/// \file
/// Basic vocabulary types shared by every component family.
#include <Eigen/Core>
#include <concepts>

namespace sph {

/// A point or vector in D dimensions with scalar type S (float or double).
template <std::floating_point S, int D>
using Vec = Eigen::Matrix<S, D, 1>;

/// A D x D tensor (strain rate, stress) with scalar type S.
template <std::floating_point S, int D>
using Mat = Eigen::Matrix<S, D, D>;

/// Dimensions a component may be instantiated for.
template <int D>
concept SupportedDimension = (D >= 1 && D <= 3);

/// eta^2 = 0.01 h^2, added to r_ab^2 in every 1 / r_ab^2 of a pair term so that it stays finite
/// for coincident particles (Monaghan 1992). One definition for the viscosities, the density
/// diffusion and the time step's mu_ab.
template <std::floating_point S>
constexpr S pair_eta2(S h) {
  return S(0.01) * h * h;
}

}  // namespace sph
