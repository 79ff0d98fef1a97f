#pragma once
/// \file
/// The density-treatment concepts: DensityTreatment, DensityFilter and DensityDiffusion.
///
/// Two kinds of component, told apart by traits:
/// - a filter re-initialises the density of each fluid particle every period() steps from a
///   kernel-weighted sum over its neighbours (reinitialises == true): order() 0 is Shepard,
///   1 is moving least squares;
/// - a diffusion term adds, during every rate evaluation, a pair term to the continuity
///   equation (diffuses == true), as delta-SPH does.
/// NoDensityTreatment has neither.
#include <concepts>

#include <sph/core/types.hpp>

namespace sph {

/// A density treatment: the traits reinitialises (a filter) and diffuses (a diffusion term),
/// and a name.
template <class F>
concept DensityTreatment = requires(const F& f) {
  { F::reinitialises } -> std::convertible_to<bool>;
  { F::diffuses } -> std::convertible_to<bool>;
  { F::name } -> std::convertible_to<const char*>;
};

/// A filter: order() (0 or 1) and period() in steps.
template <class F>
concept DensityFilter = DensityTreatment<F> && F::reinitialises && requires(const F& f) {
  { f.order() } -> std::convertible_to<int>;
  { f.period() } -> std::convertible_to<int>;
};

/// The per-pair quantities a density diffusion term needs.
template <std::floating_point S>
struct DiffusionPair {
  /// density of a
  S rho_a, rho_b;  ///< density of b
  S dz;            ///< z_a - z_b: the component of r_ab along the last (vertical) axis
  S r2;            ///< |r_ab|^2
  S fac;           ///< grad_a W_ab = r_ab * fac
};

/// A diffusion term: rate(pair) is the contribution of b to d rho_a/dt divided by m_b.
template <class F>
concept DensityDiffusion = DensityTreatment<F> && F::diffuses &&
    requires(const F& f, DiffusionPair<typename F::scalar_type> pair) {
      { f.rate(pair) } -> std::same_as<typename F::scalar_type>;
    };

}  // namespace sph
