#pragma once
/// \file
/// The pair-loop machinery every pass shares, written once: the neighbour runs of a cell in
/// each particle group, the gather of candidates within R into a packed buffer (flushed into
/// the pass's per-pair body when full), and the parallel loop over cells.
///
/// Each particle sums over its own neighbours (no write conflicts, no atomics), so results do
/// not depend on the number of threads.
#include <algorithm>
#include <array>
#include <cstddef>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/compaction.hpp>
#include <utility>
#include <vector>

namespace sph::detail {

/// A range of neighbour candidates, as [begin, end) positions within each group's bins (fluid,
/// boundary, ghosts), and the periodic shift of its cells.
template <std::floating_point S, int D>
struct Run {
  std::size_t fb, fe, bb, be, gb, ge;
  Vec<S, D> shift;
};

/// One run of consecutive cells along axis 0 of a cell's stencil: cell k of the run holds the
/// positions [f[k], f[k + 1]) of the fluid bins, and likewise b (boundary) and g (ghosts).
template <std::floating_point S, int D>
struct RunCells {
  std::array<std::size_t, 4> f, b, g;
  int cells;               ///< 1 to 3
  int x_first;             ///< offset along axis 0 of its first cell from the stencil's centre
  std::array<int, D> row;  ///< offsets along axes 1..D-1 of its row (row[0] is 0)
  Vec<S, D> shift;
  /// All of its cells' candidates.
  Run<S, D> whole() const {
    return {f[0], f[std::size_t(cells)], b[0], b[std::size_t(cells)],
            g[0], g[std::size_t(cells)], shift};
  }
};

/// The neighbour runs of one cell (up to 9 in 3D, 3 in 2D, more with periodic axis 0), with
/// what it takes to leave out, for each particle of the cell, the cells of a run that hold no
/// neighbour of it: the cell's bounds, R^2, and how far a particle may be from the cell it was
/// sorted into.
template <std::floating_point S, int D>
struct CellRuns {
  std::array<RunCells<S, D>, 27> runs;
  int count = 0;
  Vec<S, D> lo, hi;  ///< the cell's bounds
  S r2max;           ///< R^2
  /// Particles are within skin/2 of where they were sorted, and the cells' edges are at least
  /// R + skin; a hundredth of R more covers the rounding of positions and bounds.
  S slack;
};

/// The neighbour runs of the cell at coords (R: the interaction radius).
template <class Store, std::floating_point S, int D>
CellRuns<S, D> collect_runs(const Store& s, const CellGrid<S, D>& grid,
                            const typename CellGrid<S, D>::Coords& coords, S R) {
  CellRuns<S, D> out;
  S edge = grid.cell_size(0);
  for (int d = 0; d < D; ++d) {
    out.lo[d] = grid.domain().lo[d] + S(coords[std::size_t(d)]) * grid.cell_size(d);
    out.hi[d] = out.lo[d] + grid.cell_size(d);
    edge = std::min(edge, grid.cell_size(d));
  }
  out.r2max = R * R;
  out.slack = (edge - R) / 2 + R / 100;
  grid.for_each_neighbour_run(coords, [&](std::size_t first, std::size_t last,
                                          const Vec<S, D>& shift) {
    RunCells<S, D> run{};
    run.cells = int(last - first) + 1;
    const auto c = grid.coords_of_linear(first);
    // a run wrapped across a periodic axis 0 is one cell, on the far side of the axis
    int x_first = c[0] - coords[0];
    if (x_first > 1) x_first = -1;
    if (x_first < -1) x_first = 1;
    run.x_first = x_first;
    for (int d = 1; d < D; ++d) {
      int o = c[std::size_t(d)] - coords[std::size_t(d)];
      if (o > 1) o = -1;  // wrapped across a periodic axis
      if (o < -1) o = 1;
      run.row[std::size_t(d)] = o;
    }
    run.shift = shift;
    for (int k = 0; k <= run.cells; ++k) {
      const std::size_t cell = first + std::size_t(k);
      const std::size_t kk = std::size_t(k);
      run.f[kk] = k < run.cells ? s.fluid_bins.begin(cell) : s.fluid_bins.end(last);
      run.b[kk] = s.nb == 0       ? 0
                  : k < run.cells ? s.boundary_bins.begin(cell)
                                  : s.boundary_bins.end(last);
      run.g[kk] = s.ng == 0 ? 0 : k < run.cells ? s.ghost_bins.begin(cell) : s.ghost_bins.end(last);
    }
    out.runs[std::size_t(out.count++)] = run;
  });
  return out;
}

/// Calls f(run, xi, yi, zi) for each run of the cell that can hold a neighbour of particle i
/// (one sorted into that cell), with the run narrowed to its cells that can, and particle i's
/// position shifted by the run's periodic shift (zi = 0 in 2D). The cells left out lie
/// farther than R from particle i even if both moved by the slack since the sort, so the pairs
/// within R, and their order, are those of the whole stencil.
template <class Store, std::floating_point S, int D, class F>
inline __attribute__((always_inline)) void for_each_shifted_run(const Store& s, std::size_t i,
                                                                const CellRuns<S, D>& runs, F&& f) {
  S below[D], above[D];  // distances to the cell's faces, less the slack, at least 0
  for (int d = 0; d < D; ++d) {
    const S x = s.x[std::size_t(d)][i];
    const S b = x - runs.lo[d] - runs.slack, a = runs.hi[d] - x - runs.slack;
    below[d] = b > 0 ? b : S(0);  // (0 for a position that is not a number: nothing left out)
    above[d] = a > 0 ? a : S(0);
  }
  for (int r = 0; r < runs.count; ++r) {
    const RunCells<S, D>& cells = runs.runs[std::size_t(r)];
    S d2 = 0;  // squared distance of the row from particle i across axes 1..D-1
    for (int d = 1; d < D; ++d) {
      const int o = cells.row[std::size_t(d)];
      const S gap = o < 0 ? below[d] : (o > 0 ? above[d] : S(0));
      d2 += gap * gap;
    }
    if (d2 >= runs.r2max) continue;
    // the run's cells along axis 0 that may hold a neighbour: offsets from lo_x to hi_x
    const int lo_x = below[0] * below[0] + d2 < runs.r2max ? -1 : 0;
    const int hi_x = above[0] * above[0] + d2 < runs.r2max ? 1 : 0;
    const int k_lo = std::max(lo_x - cells.x_first, 0);
    const int k_hi = std::min(hi_x - cells.x_first, cells.cells - 1);
    if (k_lo > k_hi) continue;
    const std::size_t a = std::size_t(k_lo), b = std::size_t(k_hi) + 1;
    const Run<S, D> run{cells.f[a], cells.f[b], cells.b[a], cells.b[b],
                        cells.g[a], cells.g[b], cells.shift};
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
