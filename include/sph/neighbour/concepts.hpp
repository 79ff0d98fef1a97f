#pragma once
/// \file
/// The NeighbourSearch concept: a structure built from positions that visits, for a particle,
/// every other particle closer than its radius, or every such pair once.
#include <concepts>
#include <cstddef>
#include <span>
#include <sph/core/types.hpp>

namespace sph {

namespace detail {
/// Archetype of the callable passed to for_each_neighbour: (j, r_ij = x_i - x_j, |r_ij|^2).
template <class S, int D>
struct NeighbourVisitorArchetype {
  void operator()(std::size_t, const Vec<S, D>&, S) const {}
};
/// Archetype of the callable passed to for_each_pair: (i, j, r_ij = x_i - x_j, |r_ij|^2).
template <class S, int D>
struct PairVisitorArchetype {
  void operator()(std::size_t, std::size_t, const Vec<S, D>&, S) const {}
};
}  // namespace detail

/// A neighbour search in dimension N::dimension with scalar N::scalar_type.
/// - build(positions) (re)builds it; positions are those of particles 0..n-1;
/// - radius() is the interaction radius R: pairs with |r_ij| < R are neighbours;
/// - for_each_neighbour(i, f) calls f(j, r_ij, r_ij^2) for each j != i within R, where
///   r_ij = x_i - x_j is the minimum-image displacement on periodic axes;
/// - for_each_pair(f) calls f(i, j, r_ij, r_ij^2) once for each unordered neighbour pair.
template <class N>
concept NeighbourSearch = std::floating_point<typename N::scalar_type> &&
    requires(N& search, const N& csearch,
             std::span<const Vec<typename N::scalar_type, N::dimension>> positions, std::size_t i,
             detail::NeighbourVisitorArchetype<typename N::scalar_type, N::dimension> visit,
             detail::PairVisitorArchetype<typename N::scalar_type, N::dimension> visit_pair) {
  { N::dimension } -> std::convertible_to<int>;
  search.build(positions);
  { csearch.radius() } -> std::same_as<typename N::scalar_type>;
  { csearch.size() } -> std::same_as<std::size_t>;
  csearch.for_each_neighbour(i, visit);
  csearch.for_each_pair(visit_pair);
};

}  // namespace sph
