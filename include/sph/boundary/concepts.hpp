#pragma once
/// \file
/// The BoundaryTreatment and DensityEvolvingBoundary concepts. A boundary component says how
/// the density (and so the pressure) of boundary particles is obtained: pointwise physics
/// that the solver's boundary pass sums over each boundary particle's fluid neighbours.
#include <concepts>

namespace sph {

/// The quantities of one pair a-b, a a boundary particle and b a fluid neighbour (or its mirror
/// ghost), that a boundary's density rate needs.
template <std::floating_point S>
struct BoundaryPair {
  S vr;   ///< v_ab . r_ab, with the boundary particle's own velocity v_a = 0
  S fac;  ///< grad_a W_ab = r_ab * fac
};

/// A boundary whose particles evolve density: density_rate(pair) is the contribution of fluid
/// neighbour b to d rho_a/dt, divided by m_b.
template <class B>
concept DensityEvolvingBoundary = requires(const B& b, BoundaryPair<typename B::scalar_type> pair) {
  { b.density_rate(pair) } -> std::same_as<typename B::scalar_type>;
};

/// A boundary treatment. evolves_density: boundary particles integrate a density rate from
/// their fluid neighbours, and then density_rate says what it is (DensityEvolvingBoundary);
/// admissible_density(rho) is the density a boundary particle keeps when an update gives it rho
/// (the solver applies it before every rate evaluation and after every step; to keep walls from
/// pulling, for example).
template <class B>
concept BoundaryTreatment = std::floating_point<typename B::scalar_type> &&
    requires(const B& b, typename B::scalar_type rho) {
  { B::evolves_density } -> std::convertible_to<bool>;
  { b.admissible_density(rho) } -> std::same_as<typename B::scalar_type>;
  { B::name } -> std::convertible_to<const char*>;
} &&(!B::evolves_density || DensityEvolvingBoundary<B>);

}  // namespace sph
