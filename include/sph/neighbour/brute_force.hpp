#pragma once
/// \file
/// The brute-force O(N^2) neighbour search.
#include <array>
#include <cmath>
#include <cstddef>
#include <span>
#include <sph/core/error.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/neighbour/concepts.hpp>
#include <string>
#include <vector>

namespace sph {

/// O(N^2) neighbour search, kept as the reference the cell list is tested against.
template <std::floating_point S, int D>
class BruteForce {
 public:
  using scalar_type = S;               ///< Scalar type of positions and distances.
  static constexpr int dimension = D;  ///< Spatial dimension.

  /// Interaction radius radius > 0; no periodic axes.
  explicit BruteForce(S radius) : radius_(radius) { detail::require_positive("radius", radius); }

  /// Minimum-image distances on the periodic axes of domain.
  BruteForce(S radius, const Domain<S, D>& domain) : radius_(radius), domain_(domain) {
    detail::require_positive("radius", radius);
  }

  /// The interaction radius R.
  S radius() const { return radius_; }
  /// Number of particles of the last build().
  std::size_t size() const { return positions_.size(); }

  /// Copies the positions; throws sph::invalid_argument if one is not finite.
  void build(std::span<const Vec<S, D>> positions) {
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if (!positions[i].allFinite()) {
        throw invalid_argument("sph: position of particle " + std::to_string(i) + " is not finite");
      }
    }
    positions_.assign(positions.begin(), positions.end());
  }

  /// f(j, r_ij, r_ij^2) for every particle j != i with |r_ij| < radius.
  template <class F>
  void for_each_neighbour(std::size_t i, F&& f) const {
    for (std::size_t j = 0; j < positions_.size(); ++j) {
      if (j == i) continue;
      const Vec<S, D> rij = displacement(positions_[i], positions_[j]);
      const S r2 = rij.squaredNorm();
      if (r2 < radius_ * radius_) f(j, rij, r2);
    }
  }

  /// f(i, j, r_ij, r_ij^2) once for each pair i < j closer than radius.
  template <class F>
  void for_each_pair(F&& f) const {
    for (std::size_t i = 0; i < positions_.size(); ++i) {
      for (std::size_t j = i + 1; j < positions_.size(); ++j) {
        const Vec<S, D> rij = displacement(positions_[i], positions_[j]);
        const S r2 = rij.squaredNorm();
        if (r2 < radius_ * radius_) f(i, j, rij, r2);
      }
    }
  }

 private:
  Vec<S, D> displacement(const Vec<S, D>& xi, const Vec<S, D>& xj) const {
    Vec<S, D> rij = xi - xj;
    for (int d = 0; d < D; ++d) {
      if (!domain_.periodic[d]) continue;
      const S period = domain_.hi[d] - domain_.lo[d];
      rij[d] -= period * std::round(rij[d] / period);
    }
    return rij;
  }

  S radius_;
  Domain<S, D> domain_{};
  std::vector<Vec<S, D>> positions_;
};

static_assert(NeighbourSearch<BruteForce<double, 3>>, "BruteForce must satisfy NeighbourSearch");

}  // namespace sph
