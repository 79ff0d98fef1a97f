#pragma once
/// \file
/// The cell-linked-list neighbour search.
#include <cstddef>
#include <span>
#include <sph/core/error.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/neighbour/concepts.hpp>
#include <string>
#include <vector>

namespace sph {

/// Cell-linked list (Hockney & Eastwood 1988; Monaghan & Lattanzio 1985) on a uniform grid of
/// cell edge >= R: the neighbours of a particle lie in its own and the adjacent cells, so a
/// build is O(N) (counting sort by cell) and a query visits 3^D cells.
template <std::floating_point S, int D>
class CellList {
 public:
  using scalar_type = S;               ///< Scalar type of positions and distances.
  static constexpr int dimension = D;  ///< Spatial dimension.

  /// Non-periodic search over the bounding box of the positions given to build().
  explicit CellList(S radius) : radius_(radius), fit_bounds_(true) {
    detail::require_positive("radius", radius);
  }

  /// Search over a fixed domain; positions must lie inside it, and periodic axes wrap.
  CellList(S radius, const Domain<S, D>& domain)
      : radius_(radius), fit_bounds_(false), grid_(domain, radius) {}

  /// The interaction radius R.
  S radius() const { return radius_; }
  /// Number of particles of the last build().
  std::size_t size() const { return positions_.size(); }
  /// The cell grid of the last build().
  const CellGrid<S, D>& grid() const { return grid_; }

  /// Sorted position k holds particle order()[k]; cell c holds sorted positions
  /// [cell_begin(c), cell_begin(c + 1)).
  std::span<const std::uint32_t> order() const { return bins_.order; }
  /// First sorted position of cell (cell_begin(cell_count()) is the particle count).
  std::size_t cell_begin(std::size_t cell) const { return bins_.begin(cell); }

  /// Bins the positions into cells (a stable counting sort); throws sph::invalid_argument if
  /// there are 2^32 or more, or one is not finite or lies outside the domain.
  void build(std::span<const Vec<S, D>> positions) {
    detail::require(positions.size() < (std::size_t(1) << 32), "particle count", positions.size(),
                    "must be < 2^32");
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if (!positions[i].allFinite()) {
        throw invalid_argument("sph: position of particle " + std::to_string(i) + " is not finite");
      }
    }
    if (fit_bounds_) fit_grid(positions);
    bins_.keys.resize(positions.size());
    for (std::size_t i = 0; i < positions.size(); ++i) {
      if (!grid_.contains(positions[i])) {
        throw invalid_argument("sph: position of particle " + std::to_string(i) +
                               " lies outside the search domain");
      }
      bins_.keys[i] = std::uint32_t(grid_.linear(grid_.coords(positions[i])));
    }
    bins_.sort(grid_.cell_count());
    sorted_.resize(positions.size());
    for (std::size_t k = 0; k < positions.size(); ++k) sorted_[k] = positions[bins_.order[k]];
    positions_.assign(positions.begin(), positions.end());
  }

  /// f(j, r_ij, r_ij^2) for every particle j != i with |r_ij| < radius.
  template <class F>
  void for_each_neighbour(std::size_t i, F&& f) const {
    const Vec<S, D> xi = positions_.at(i);
    visit_near(xi, [&](std::size_t k, const Vec<S, D>& rij, S r2) {
      const std::size_t j = bins_.order[k];
      if (j != i) f(j, rij, r2);
    });
  }

  /// f(j, x - x_j, |x - x_j|^2) for every particle j with |x - x_j| < radius, for any point x
  /// inside the domain (probes, gauges).
  template <class F>
  void for_each_near(const Vec<S, D>& x, F&& f) const {
    if (positions_.empty() || !grid_.contains(x)) return;
    visit_near(x, [&](std::size_t k, const Vec<S, D>& rij, S r2) { f(bins_.order[k], rij, r2); });
  }

  /// f(i, j, r_ij, r_ij^2) once for each unordered pair closer than radius.
  template <class F>
  void for_each_pair(F&& f) const {
    if (positions_.empty()) return;
    const S r2max = radius_ * radius_;
    for (std::size_t c = 0; c < grid_.cell_count(); ++c) {
      if (bins_.begin(c) == bins_.end(c)) continue;
      grid_.for_each_neighbour_run(
          grid_.coords_of_linear(c),
          [&](std::size_t first, std::size_t last, const Vec<S, D>& shift) {
            const std::size_t jb = bins_.begin(first), je = bins_.end(last);
            for (std::size_t ka = bins_.begin(c); ka < bins_.end(c); ++ka) {
              for (std::size_t kb = std::max(jb, ka + 1); kb < je; ++kb) {
                const Vec<S, D> rij = (sorted_[ka] - sorted_[kb]) - shift;
                const S r2 = rij.squaredNorm();
                if (r2 < r2max) f(bins_.order[ka], bins_.order[kb], rij, r2);
              }
            }
          });
    }
  }

 private:
  template <class F>
  void visit_near(const Vec<S, D>& x, F&& f) const {
    const S r2max = radius_ * radius_;
    grid_.for_each_neighbour_run(
        grid_.coords(x), [&](std::size_t first, std::size_t last, const Vec<S, D>& shift) {
          for (std::size_t k = bins_.begin(first); k < bins_.end(last); ++k) {
            const Vec<S, D> rij = (x - sorted_[k]) - shift;
            const S r2 = rij.squaredNorm();
            if (r2 < r2max) f(k, rij, r2);
          }
        });
  }

  void fit_grid(std::span<const Vec<S, D>> positions) {
    Domain<S, D> box;
    if (!positions.empty()) {
      box.lo = positions[0];
      box.hi = positions[0];
      for (const auto& p : positions) {
        box.lo = box.lo.cwiseMin(p);
        box.hi = box.hi.cwiseMax(p);
      }
    }
    grid_ = CellGrid<S, D>(box, radius_);
  }

  S radius_;
  bool fit_bounds_;
  CellGrid<S, D> grid_{};
  detail::CellBins bins_;
  std::vector<Vec<S, D>> positions_;
  std::vector<Vec<S, D>> sorted_;
};

static_assert(NeighbourSearch<CellList<double, 3>>, "CellList must satisfy NeighbourSearch");

}  // namespace sph
