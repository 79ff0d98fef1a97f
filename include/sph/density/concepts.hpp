#pragma once
/// \file
/// The density-treatment concepts: DensityTreatment, DensityFilter and DensityDiffusion.
///
/// Two kinds of component, told apart by traits:
/// - a filter re-initialises the density of each fluid particle every period() steps from a
///   kernel-weighted sum over its neighbours (reinitialises == true): the solver's filter pass
///   visits the neighbours, the filter accumulates each pair (add) into its own Sums and turns
///   them into the new density (density), as Shepard and moving least squares do;
/// - a diffusion term adds, during every rate evaluation, a pair term to the continuity
///   equation (diffuses == true), as delta-SPH does.
/// NoDensityTreatment has neither.
#include <Eigen/Core>
#include <concepts>
#include <sph/core/types.hpp>
#include <utility>

namespace sph {

/// A density treatment: the traits reinitialises (a filter) and diffuses (a diffusion term),
/// and a name.
template <class F>
concept DensityTreatment = requires(const F& f) {
  { F::reinitialises } -> std::convertible_to<bool>;
  { F::diffuses } -> std::convertible_to<bool>;
  { F::name } -> std::convertible_to<const char*>;
};

/// One neighbour b of a particle a in a filter's sum, in double precision whatever the
/// solver's scalar (the sums of a moment matrix lose digits in float).
template <int D>
struct FilterPair {
  Eigen::Matrix<double, D, 1> r_over_h;  ///< (x_a - x_b) / h
  double w;                              ///< W_ab
  double volume;                         ///< m_b / rho_b
  double mass;                           ///< m_b
};

/// A filter's new density for one particle; fell_back: the filter used a lower-order estimate
/// there (counted in SolverCounters::mls_fallbacks).
struct FilteredDensity {
  double rho;              ///< the re-initialised density
  bool fell_back = false;  ///< a lower-order estimate was used
};

/// A filter in D dimensions: period() in steps; a default-constructible accumulator
/// `template <int D> struct Sums`; add(sums, pair) for every neighbour within the support (the
/// particle itself included); density(sums, rho_a) the re-initialised density of a particle
/// whose density is rho_a now (a filter may keep it, where its sums say too little).
template <class F, int D>
concept DensityFilter = DensityTreatment<F> && F::reinitialises &&
    requires(const F& f, typename F::template Sums<D>& sums, const FilterPair<D>& pair) {
  { f.period() } -> std::convertible_to<int>;
  requires std::default_initializable<typename F::template Sums<D>>;
  f.add(sums, pair);
  { f.density(std::as_const(sums), double{}) } -> std::same_as<FilteredDensity>;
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
