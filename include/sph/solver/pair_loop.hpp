#pragma once
/// \file
/// The pair-loop machinery every pass shares, written once: the neighbour runs of a cell in
/// each particle group, the gather of candidates within R into a packed buffer (flushed into
/// the pass's per-pair body when full), and the parallel loop over cells.
///
/// Each particle sums over its own neighbours (no write conflicts, no atomics), so results do
/// not depend on the number of threads.
#include <array>
#include <cstddef>
#include <sph/neighbour/cell_grid.hpp>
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

/// Calls f(run, xi, yi, zi) for each of the nruns runs, with particle i's position shifted
/// by the run's periodic shift (zi = 0 in 2D).
template <class Store, std::floating_point S, int D, class F>
inline __attribute__((always_inline)) void for_each_shifted_run(const Store& s, std::size_t i,
                                                                const Runs<S, D>& runs, int nruns,
                                                                F&& f) {
  for (int r = 0; r < nruns; ++r) {
    const Run<S, D>& run = runs[std::size_t(r)];
    const S xi = s.x[0][i] - run.shift[0], yi = s.x[1][i] - run.shift[1];
    const S zi = D == 3 ? s.x[D - 1][i] - run.shift[D - 1] : S(0);
    f(run, xi, yi, zi);
  }
}

/// Appends to buf every candidate j in [jb, je) within R of (xi, yi, zi) (r2max = R^2), calling
/// flush() whenever buf is full; flush must empty it.
template <std::floating_point S, int D, class Flush>
inline __attribute__((always_inline)) void gather_within(S xi, S yi, S zi, const S* sx, const S* sy,
                                                         const S* sz, std::size_t jb,
                                                         std::size_t je, S r2max,
                                                         NeighbourBuffer<S>& buf, Flush&& flush) {
  for (std::size_t j = jb; j < je;) {
    j = compact_within<S, D>(xi, yi, zi, sx, sy, sz, j, je, r2max, buf);
    if (buf.full()) flush();
  }
}

/// Calls f(cell, &buffer) for every cell in cells, in parallel over cells, each thread with
/// its own neighbour buffer.
template <std::floating_point S, class F>
void parallel_over_cells(const std::vector<std::size_t>& cells, F&& f) {
  const std::ptrdiff_t nc = std::ptrdiff_t(cells.size());
#pragma omp parallel
  {
    NeighbourBuffer<S> buffer;
#pragma omp for schedule(dynamic, 8)
    for (std::ptrdiff_t ci = 0; ci < nc; ++ci) f(cells[std::size_t(ci)], &buffer);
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
