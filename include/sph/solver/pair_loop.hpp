#pragma once
/// \file
/// The pair-loop machinery every pass shares, written once: the neighbour runs of a cell in
/// each particle group, the candidate list of a cell gathered from them (cell_candidates.hpp),
/// and the parallel loop over cells.
///
/// Each particle sums over its own neighbours (no write conflicts, no atomics), so results do
/// not depend on the number of threads.
#include <algorithm>
#include <array>
#include <cstddef>
#include <sph/core/thread_governor.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/cell_candidates.hpp>
#include <sph/solver/compaction.hpp>
#include <utility>
#include <vector>

namespace sph::detail {

/// The neighbour runs of one cell, as [begin, end) positions within each group's bins
/// (fluid, boundary, ghosts), and the periodic shift of the run.
template <std::floating_point S, int D>
struct Run {
  std::size_t fb, fe, bb, be, gb, ge;
  Vec<S, D> shift;
};

/// Up to 27 runs (3D; 9 in 2D) of one cell.
template <std::floating_point S, int D>
using Runs = std::array<Run<S, D>, 27>;

/// Fills runs with the neighbour runs of the cell at coords; returns how many there are.
template <class Store, std::floating_point S, int D>
int collect_runs(const Store& s, const CellGrid<S, D>& grid,
                 const typename CellGrid<S, D>::Coords& coords, Runs<S, D>& runs) {
  int nruns = 0;
  grid.for_each_neighbour_run(
      coords, [&](std::size_t first, std::size_t last, const Vec<S, D>& shift) {
        Run<S, D> run{s.fluid_bins.begin(first), s.fluid_bins.end(last), 0, 0, 0, 0, shift};
        if (s.nb > 0) {
          run.bb = s.boundary_bins.begin(first);
          run.be = s.boundary_bins.end(last);
        }
        if (s.ng > 0) {
          run.gb = s.ghost_bins.begin(first);
          run.ge = s.ghost_bins.end(last);
        }
        runs[std::size_t(nruns++)] = run;
      });
  return nruns;
}

/// A particle group of a neighbour run.
enum class RunGroup { fluid, boundary, ghost };

/// Appends to list the candidates near box of the groups of each of the nruns runs, run after
/// run and within a run in the order of groups: the order in which a particle visited its
/// runs, so that its packed neighbours keep the order of its sums.
template <class Store, std::floating_point S, int D, std::size_t G>
void append_runs(const Store& s, const CellBox<S>& box, const Runs<S, D>& runs, int nruns,
                 const std::array<RunGroup, G>& groups, CandidateList<S>& list) {
  const S* sx = s.x[0].data();
  const S* sy = s.x[1].data();
  const S* sz = s.x[D - 1].data();
  const std::size_t nb = s.nb, ghost0 = s.nb + s.nf;
  for (int r = 0; r < nruns; ++r) {
    const Run<S, D>& run = runs[std::size_t(r)];
    for (const RunGroup g : groups) {
      if (g == RunGroup::fluid) {
        append_near_box<S, D>(box, run.shift, sx, sy, sz, nb + run.fb, nb + run.fe, list);
      } else if (g == RunGroup::boundary) {
        append_near_box<S, D>(box, run.shift, sx, sy, sz, run.bb, run.be, list);
      } else {
        append_near_box<S, D>(box, run.shift, sx, sy, sz, ghost0 + run.gb, ghost0 + run.ge, list);
      }
    }
  }
}

/// What each thread of a pair loop reuses from cell to cell: the packed neighbours of one
/// particle and the candidate list of one cell.
template <std::floating_point S>
struct PairScratch {
  NeighbourBuffer<S> buffer;
  CandidateList<S> list;
};

/// Cells per chunk of a pair loop's dynamic schedule, for cell_count cells: about a 32nd of
/// each thread's share, between 8 and 64. Longer chunks measured faster on two threads with
/// many cells (docs/performance.md), and at least 32 chunks per thread keep the threads
/// balanced where there are few. No result depends on it: each particle sums its own neighbours.
inline int cells_per_chunk(std::size_t cell_count) {
  const std::size_t per_thread = cell_count / std::size_t(32 * available_threads());
  return int(std::clamp<std::size_t>(per_thread, 8, 64));
}

/// Calls f(cell, &scratch) for every cell in cells, in parallel over cells, each thread with
/// its own scratch.
template <std::floating_point S, class F>
void parallel_over_cells(const std::vector<std::size_t>& cells, F&& f) {
  const std::ptrdiff_t nc = std::ptrdiff_t(cells.size());
  // (unused without OpenMP)
  [[maybe_unused]] const int chunk = cells_per_chunk(cells.size());
#pragma omp parallel
  {
    PairScratch<S> scratch;
#pragma omp for schedule(dynamic, chunk)
    for (std::ptrdiff_t ci = 0; ci < nc; ++ci) f(cells[std::size_t(ci)], &scratch);
  }
}

/// Visits every particle j of s (boundary, fluid, mirror ghosts) with |point - x_j| < R:
/// f(j, point - x_j, |point - x_j|^2). Positions must be within skin/2 of their last sort.
template <class Store, std::floating_point S, int D, class F>
void for_each_within(const Store& s, const CellGrid<S, D>& grid, const Vec<S, D>& point, S R,
                     F&& f) {
  if (!grid.contains([&](int d) { return point[d]; })) return;
  const S r2max = R * R;
  auto visit = [&](const CellBins& bins, std::size_t offset) {
    grid.for_each_neighbour_run(grid.coords([&](int d) { return point[d]; }),
                                [&](std::size_t first, std::size_t last, const Vec<S, D>& shift) {
                                  for (std::size_t k = bins.begin(first); k < bins.end(last); ++k) {
                                    const std::size_t j = offset + k;
                                    const Vec<S, D> rij = point - (Store::gather(s.x, j) + shift);
                                    const S r2 = rij.squaredNorm();
                                    if (r2 < r2max) f(j, rij, r2);
                                  }
                                });
  };
  if (s.nb > 0) visit(s.boundary_bins, 0);
  if (s.nf > 0) visit(s.fluid_bins, s.nb);
  if (s.ng > 0) visit(s.ghost_bins, s.nb + s.nf);
}

}  // namespace sph::detail
