#pragma once
/// \file
/// Domain decomposition for running one scene on several processes: the cells of the solver's
/// neighbour grid, in the order of a Hilbert curve (hilbert.hpp), cut into one contiguous piece
/// per rank so that every piece holds about the same work (the curve partitions of Warren &
/// Salmon 1993 and of SPH-EXA's Cornerstone domain, Keller et al. 2023). A rank owns the
/// particles in its cells and needs, as halo, the particles of every other rank's cell that lies
/// in the 3^D stencil of one of its cells: with cells of edge >= R + skin that is every particle
/// its pair loops can reach, so that its own particles' sums visit the same candidates, in the
/// same order, as in one process. Particles that also sum around a point away from themselves
/// (mDBC's boundary particles at their ghost nodes, English et al. 2022) add that point's stencil
/// to the halo (FarRead). Nothing here needs MPI; mpi.hpp moves the particles.
#include <algorithm>
#include <cmath>
#include <compare>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>
#include <sph/distributed/hilbert.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <string>
#include <utility>
#include <vector>

namespace sph::distributed {

/// Work of cell c of grid for the balance, from fluid(k) and boundary(k), the fluid and
/// boundary particles of cell k: the candidates the pair loops visit (each fluid particle scans
/// every particle of its 3^D stencil, each boundary particle, where its density evolves, the
/// fluid of its stencil), plus one per particle for the pointwise passes.
template <std::floating_point S, int D, class Fluid, class Boundary>
double cell_work(const CellGrid<S, D>& grid, std::size_t c, Fluid&& fluid, Boundary&& boundary) {
  const double nf = double(fluid(c)), nb = double(boundary(c));
  if (nf + nb == 0) return 0.0;
  double all = 0, wet = 0;
  grid.for_each_neighbour_run(grid.coords_of_linear(c),
                              [&](std::size_t first, std::size_t last, const auto&) {
                                for (std::size_t k = first; k <= last; ++k) {
                                  wet += double(fluid(k));
                                  all += double(fluid(k)) + double(boundary(k));
                                }
                              });
  return nf * all + nb * wet + nf + nb;
}

/// cell_work of every cell of grid, from the fluid and boundary particles per cell.
template <std::floating_point S, int D>
std::vector<double> pair_loop_work(const CellGrid<S, D>& grid,
                                   std::span<const std::uint32_t> fluid_per_cell,
                                   std::span<const std::uint32_t> boundary_per_cell) {
  require(fluid_per_cell.size() == grid.cell_count(), "fluid_per_cell size", fluid_per_cell.size(),
          "must be the grid's cell count");
  require(boundary_per_cell.size() == grid.cell_count(), "boundary_per_cell size",
          boundary_per_cell.size(), "must be the grid's cell count");
  std::vector<double> work(grid.cell_count(), 0.0);
  auto fluid = [&](std::size_t k) { return fluid_per_cell[k]; };
  auto boundary = [&](std::size_t k) { return boundary_per_cell[k]; };
  for (std::size_t c = 0; c < grid.cell_count(); ++c) work[c] = cell_work(grid, c, fluid, boundary);
  return work;
}

/// Largest work of a rank over the mean (1: perfectly balanced); 1 when there is no work.
inline double imbalance(std::span<const double> work_per_rank) {
  if (work_per_rank.empty()) return 1.0;
  double total = 0, largest = 0;
  for (const double w : work_per_rank) {
    total += w;
    largest = std::max(largest, w);
  }
  return total > 0 ? largest * double(work_per_rank.size()) / total : 1.0;
}

/// A cell some of whose particles also sum the particles within reach of a point in cell `at`
/// (mDBC: a boundary particle of `from` interpolates at its ghost node in `at`): the owner of
/// `from` needs the 3^D stencil of `at` as well as that of `from`. Both are linear cell indices.
struct FarRead {
  std::uint32_t from;  ///< the cell of the particles that read
  std::uint32_t at;    ///< the cell of the point they read around
  /// Ordered by from, then at (for sorting and removing repeats).
  auto operator<=>(const FarRead&) const = default;
};

/// The far reads of boundary particles at x that interpolate at their ghost nodes x + offset
/// (one offset per particle): (the cell of x, the cell of the ghost node) for every ghost node
/// inside the grid and in another cell, each pair once, computed as the ghost-node pass computes
/// the node.
template <std::floating_point S, int D>
std::vector<FarRead> ghost_node_reads(const CellGrid<S, D>& grid, std::span<const Vec<S, D>> x,
                                      std::span<const Vec<S, D>> offset) {
  require(offset.size() == x.size(), "ghost offsets", offset.size(),
          "must be one per boundary particle (" + std::to_string(x.size()) + ")");
  std::vector<FarRead> reads;
  for (std::size_t k = 0; k < x.size(); ++k) {
    Vec<S, D> ghost;
    for (int d = 0; d < D; ++d) ghost[d] = x[k][d] + offset[k][d];
    if (!grid.contains([&](int d) { return ghost[d]; })) continue;
    const auto from = grid.linear(grid.coords([&](int d) { return x[k][d]; }));
    const auto at = grid.linear(grid.coords([&](int d) { return ghost[d]; }));
    if (at != from) reads.push_back({std::uint32_t(from), std::uint32_t(at)});
  }
  std::sort(reads.begin(), reads.end());
  reads.erase(std::unique(reads.begin(), reads.end()), reads.end());
  return reads;
}

/// The cells of a CellGrid cut along the Hilbert curve into `ranks` contiguous pieces of about
/// equal work. Each cut is placed at the cell boundary nearest to its share r W / ranks of the
/// total work W, so that no rank gets more than W / ranks plus the largest work of one cell.
/// Deterministic: the same grid and work give the same pieces on every rank.
template <std::floating_point S, int D>
class CurveDecomposition {
 public:
  /// Cuts grid's cells, weighted by cell_work (one finite value >= 0 per cell), into `ranks`
  /// pieces (1 <= ranks <= the cell count). Without any work the pieces have equal cell counts.
  /// far_reads (any order, repeats allowed) widen the halo where particles read beyond their
  /// own stencil.
  CurveDecomposition(const CellGrid<S, D>& grid, std::span<const double> cell_work, int ranks,
                     std::vector<FarRead> far_reads = {})
      : grid_(grid), ranks_(ranks), by_from_(std::move(far_reads)) {
    static_assert(D == 2 || D == 3, "the decomposition is provided for 2D and 3D grids");
    const std::size_t n = grid.cell_count();
    require(cell_work.size() == n, "cell_work size", cell_work.size(),
            "must be the grid's cell count");
    require(ranks >= 1 && std::size_t(ranks) <= n, "ranks", ranks,
            "must be in [1, " + std::to_string(n) + "] (at most one rank per cell)");
    int widest = 1;
    for (int d = 0; d < D; ++d) widest = std::max(widest, grid.cells(d));
    const int bits = hilbert_bits_for(widest);
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(n);
    for (std::size_t c = 0; c < n; ++c) {
      const auto cc = grid.coords_of_linear(c);
      std::array<std::uint32_t, D> u;
      for (int d = 0; d < D; ++d) u[std::size_t(d)] = std::uint32_t(cc[std::size_t(d)]);
      keyed[c] = {hilbert_index<D>(u, bits), std::uint32_t(c)};
    }
    std::sort(keyed.begin(), keyed.end());
    curve_.resize(n);
    for (std::size_t k = 0; k < n; ++k) curve_[k] = keyed[k].second;

    // prefix[k]: work of the first k cells along the curve
    std::vector<double> prefix(n + 1, 0.0);
    for (std::size_t k = 0; k < n; ++k) {
      const double w = cell_work[curve_[k]];
      if (!std::isfinite(w) || w < 0) {
        require(false, "cell_work of cell " + std::to_string(curve_[k]), w,
                "must be finite and >= 0");
      }
      prefix[k + 1] = prefix[k] + w;
    }
    const double total = prefix[n];
    starts_.assign(std::size_t(ranks) + 1, 0);
    starts_[std::size_t(ranks)] = n;
    for (int r = 1; r < ranks; ++r) {
      std::size_t cut;
      if (total > 0) {
        const double share = total * double(r) / double(ranks);
        cut = std::size_t(std::lower_bound(prefix.begin(), prefix.end(), share) - prefix.begin());
        if (cut > 0 && share - prefix[cut - 1] < prefix[cut] - share) --cut;
      } else {
        cut = n * std::size_t(r) / std::size_t(ranks);
      }
      // every piece keeps at least one cell, so that each rank has a place in the curve
      const std::size_t lo = starts_[std::size_t(r - 1)] + 1, hi = n - std::size_t(ranks - r);
      starts_[std::size_t(r)] = std::clamp(cut, lo, hi);
    }
    owner_.resize(n);
    for (int r = 0; r < ranks; ++r) {
      for (std::size_t k = starts_[std::size_t(r)]; k < starts_[std::size_t(r) + 1]; ++k) {
        owner_[curve_[k]] = r;
      }
    }
    for (const FarRead& f : by_from_) {
      if (f.from >= n || f.at >= n) {
        require(false, "far read (" + std::to_string(f.from) + ", " + std::to_string(f.at) + ")",
                std::max(f.from, f.at),
                "must name cells below the grid's cell count " + std::to_string(n));
      }
    }
    std::sort(by_from_.begin(), by_from_.end());
    by_from_.erase(std::unique(by_from_.begin(), by_from_.end()), by_from_.end());
    by_at_ = by_from_;
    std::sort(by_at_.begin(), by_at_.end(), [](const FarRead& a, const FarRead& b) {
      return a.at != b.at ? a.at < b.at : a.from < b.from;
    });
  }

  /// Number of pieces.
  int ranks() const { return ranks_; }
  /// The grid the pieces are made of.
  const CellGrid<S, D>& grid() const { return grid_; }
  /// The rank that owns a cell (a linear index of grid()).
  int owner(std::size_t cell) const { return owner_[cell]; }
  /// The cells of a rank, in curve order.
  std::span<const std::uint32_t> cells_of(int rank) const {
    return std::span<const std::uint32_t>(curve_).subspan(
        starts_[std::size_t(rank)], starts_[std::size_t(rank) + 1] - starts_[std::size_t(rank)]);
  }

  /// The work of each rank under cell_work (one value per cell).
  std::vector<double> work_per_rank(std::span<const double> cell_work) const {
    std::vector<double> work(std::size_t(ranks_), 0.0);
    for (std::size_t c = 0; c < owner_.size(); ++c) work[std::size_t(owner_[c])] += cell_work[c];
    return work;
  }

  /// The cells, in increasing linear index, that rank does not own and that lie in the 3^D
  /// stencil of a cell it owns, or of the `at` of a far read from one (periodic axes wrap): the
  /// halo it must receive.
  std::vector<std::uint32_t> halo_cells(int rank) const {
    std::vector<std::uint32_t> halo;
    auto add = [&](std::size_t k) {
      if (owner_[k] != rank) halo.push_back(std::uint32_t(k));
    };
    for (const std::uint32_t c : cells_of(rank)) {
      for_each_stencil_cell(c, add);
      const auto reads =
          std::equal_range(by_from_.begin(), by_from_.end(), FarRead{c, 0},
                           [](const FarRead& a, const FarRead& b) { return a.from < b.from; });
      for (auto f = reads.first; f != reads.second; ++f) for_each_stencil_cell(f->at, add);
    }
    std::sort(halo.begin(), halo.end());
    halo.erase(std::unique(halo.begin(), halo.end()), halo.end());
    return halo;
  }

  /// The ranks, other than its owner and in increasing order, whose halo holds cell: those that
  /// own a cell of its stencil, or the `from` of a far read whose `at` lies in its stencil (the
  /// stencil is symmetric, periodic axes included).
  std::vector<int> halo_destinations(std::size_t cell) const {
    std::vector<int> ranks;
    const int own = owner_[cell];
    auto add = [&](int q) {
      if (q != own) ranks.push_back(q);
    };
    for_each_stencil_cell(cell, [&](std::size_t k) {
      add(owner_[k]);
      const auto reads =
          std::equal_range(by_at_.begin(), by_at_.end(), FarRead{0, std::uint32_t(k)},
                           [](const FarRead& a, const FarRead& b) { return a.at < b.at; });
      for (auto f = reads.first; f != reads.second; ++f) add(owner_[f->from]);
    });
    std::sort(ranks.begin(), ranks.end());
    ranks.erase(std::unique(ranks.begin(), ranks.end()), ranks.end());
    return ranks;
  }

 private:
  template <class F>
  void for_each_stencil_cell(std::size_t cell, F&& f) const {
    grid_.for_each_neighbour_run(grid_.coords_of_linear(cell),
                                 [&](std::size_t first, std::size_t last, const auto&) {
                                   for (std::size_t k = first; k <= last; ++k) f(k);
                                 });
  }

  CellGrid<S, D> grid_;
  int ranks_;
  std::vector<std::uint32_t> curve_;  ///< cells in curve order
  std::vector<std::size_t> starts_;   ///< ranks + 1 positions in curve_: piece r is [r, r + 1)
  std::vector<int> owner_;            ///< rank of each cell
  std::vector<FarRead> by_from_;      ///< the far reads, by from, then at
  std::vector<FarRead> by_at_;        ///< the same, by at, then from
};

}  // namespace sph::distributed
