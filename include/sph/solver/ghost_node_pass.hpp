#pragma once
/// \file
/// The ghost-node pass, for boundaries that interpolate their density (InterpolatingBoundary,
/// ModifiedDynamicBoundary): each boundary particle's ghost node sums its fluid neighbours
/// (and their mirror ghosts) into GhostSums, and the boundary component turns the sums into
/// the particle's density. The pointwise physics is the component's; this file sums, with the
/// fluid pass's two phases (pair_loop.hpp): candidates packed into a buffer, then a loop over
/// the buffer that the compiler vectorises.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sph/boundary/concepts.hpp>
#include <sph/core/types.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/pair_loop.hpp>
#include <vector>

namespace sph::detail {

/// The independent sums behind a ghost node's GhostSums, over its neighbours j at
/// r = x_j - x_g with V_j = mass / rho_j: sum V W, sum V W r, sum V fac r, sum V fac r r^T (the
/// gradient block of the moments is symmetric), sum W and sum fac r (grad_g W = -fac r).
template <std::floating_point S>
struct GhostPartialSums {
  S vw = 0, vwx = 0, vwy = 0, vwz = 0;
  S vfx = 0, vfy = 0, vfz = 0;
  S vfxx = 0, vfyy = 0, vfzz = 0, vfxy = 0, vfxz = 0, vfyz = 0;
  S w = 0, fx = 0, fy = 0, fz = 0;

  /// The GhostSums (English et al. 2022, Eq. 7) of these sums, for particles of mass mass.
  template <int D>
  GhostSums<S, D> assemble(S mass) const {
    const S vwr[3] = {vwx, vwy, vwz}, vfr[3] = {vfx, vfy, vfz}, fr[3] = {fx, fy, fz};
    const S vfrr[3][3] = {{vfxx, vfxy, vfxz}, {vfxy, vfyy, vfyz}, {vfxz, vfyz, vfzz}};
    GhostSums<S, D> g;
    g.moments(0, 0) = vw;
    g.mass[0] = mass * w;
    for (int a = 0; a < D; ++a) {
      g.moments(0, 1 + a) = vwr[a];
      g.moments(1 + a, 0) = -vfr[a];
      for (int k = 0; k < D; ++k) g.moments(1 + a, 1 + k) = -vfrr[a][k];
      g.mass[1 + a] = -mass * fr[a];
    }
    return g;
  }
};

/// Adds the packed neighbours in buf (which holds x_g - x_j: the sums are over its negative)
/// to acc, and empties buf.
template <int D, class Kernel, std::floating_point S, int C>
inline void add_ghost_neighbours(const Kernel& kernel, const S* rho, S mass,
                                 NeighbourBuffer<S, C>& buf, GhostPartialSums<S>& acc) {
  S vw = 0, vwx = 0, vwy = 0, vwz = 0, vfx = 0, vfy = 0, vfz = 0;
  S vfxx = 0, vfyy = 0, vfzz = 0, vfxy = 0, vfxz = 0, vfyz = 0, sw = 0, fx = 0, fy = 0, fz = 0;
#pragma omp simd reduction(+ : vw, vwx, vwy, vwz, vfx, vfy, vfz, vfxx, vfyy, vfzz, vfxy, vfxz, \
                               vfyz, sw, fx, fy, fz)
  for (int k = 0; k < buf.n; ++k) {
    const std::size_t j = buf.j[k];
    const S rx = -buf.rx[k], ry = -buf.ry[k], rz = -buf.rz[k];
    const S q = std::sqrt(squared_distance<D>(buf.rx[k], buf.ry[k], buf.rz[k]));
    const S w = kernel.w(q), fac = kernel.grad_factor(q);
    const S vol = mass / rho[j];
    const S vwk = vol * w, vfk = vol * fac;
    vw += vwk;
    vwx += vwk * rx;
    vwy += vwk * ry;
    vwz += vwk * rz;
    vfx += vfk * rx;
    vfy += vfk * ry;
    vfz += vfk * rz;
    vfxx += vfk * rx * rx;
    vfyy += vfk * ry * ry;
    vfzz += vfk * rz * rz;
    vfxy += vfk * rx * ry;
    vfxz += vfk * rx * rz;
    vfyz += vfk * ry * rz;
    sw += w;
    fx += fac * rx;
    fy += fac * ry;
    fz += fac * rz;
  }
  acc.vw += vw;
  acc.vwx += vwx;
  acc.vwy += vwy;
  acc.vwz += vwz;
  acc.vfx += vfx;
  acc.vfy += vfy;
  acc.vfz += vfz;
  acc.vfxx += vfxx;
  acc.vfyy += vfyy;
  acc.vfzz += vfzz;
  acc.vfxy += vfxy;
  acc.vfxz += vfxz;
  acc.vfyz += vfyz;
  acc.w += sw;
  acc.fx += fx;
  acc.fy += fy;
  acc.fz += fz;
  buf.n = 0;
}

/// Sets the density of every boundary particle b in [0, nb) with owned(b) from its ghost node
/// x_b + s.ghost_offset (the fluid and mirror ghosts within R of it); a ghost node outside the
/// domain has no fluid near it. The result is admitted by the boundary component
/// (admissible_density). The ghost nodes are grouped by the cell they lie in, and each group
/// shares one candidate list (cell_candidates.hpp), gathered from the runs of that cell near
/// the box of the group's nodes. Each particle sums its own neighbours in the order of the runs,
/// so the result does not depend on the number of threads or on the grouping. A distributed run
/// leaves its halo copies (not owned) to their owners, whose halo holds every ghost node's
/// neighbours.
template <class Comp, class Store, std::floating_point S, int D, class Owned>
void ghost_node_pass(const Comp& c, Store& s, const CellGrid<S, D>& grid, S R, S mass,
                     Owned&& owned) {
  const auto& kernel = c.kernel;
  const auto& boundary = c.boundary;
  const S r2max = R * R;
  const S* rho = s.rho.data();
  const std::size_t nb = s.nb, cells = grid.cell_count();
  auto ghost_of = [&](std::size_t b) {
    Vec<S, D> ghost;
    for (int d = 0; d < D; ++d)
      ghost[d] = s.x[std::size_t(d)][b] + s.ghost_offset[std::size_t(d)][b];
    return ghost;
  };
  auto set_density = [&](std::size_t b, const GhostPartialSums<S>& acc) {
    Vec<S, D> offset;
    for (int d = 0; d < D; ++d) offset[d] = s.ghost_offset[std::size_t(d)][b];
    s.rho[b] =
        boundary.admissible_density(boundary.density(acc.template assemble<D>(mass), -offset));
  };
  // key: the cell of b's ghost node; `cells` for a node outside the grid, cells + 1 for a halo
  // copy, which is left to its owner
  CellBins groups;
  groups.keys.resize(nb);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t bi = 0; bi < std::ptrdiff_t(nb); ++bi) {
    const std::size_t b = std::size_t(bi);
    const Vec<S, D> ghost = ghost_of(b);
    std::size_t key = cells + 1;
    if (owned(b)) {
      key = grid.contains([&](int d) { return ghost[d]; })
                ? grid.linear(grid.coords([&](int d) { return ghost[d]; }))
                : cells;
    }
    groups.keys[b] = std::uint32_t(key);
  }
  groups.sort(cells + 2);
  for (std::size_t k = groups.begin(cells); k < groups.end(cells); ++k) {
    set_density(groups.order[k], GhostPartialSums<S>{});
  }
  std::vector<std::size_t> occupied;
  for (std::size_t cell = 0; cell < cells; ++cell) {
    if (groups.end(cell) > groups.begin(cell)) occupied.push_back(cell);
  }
  parallel_over_cells<S>(occupied, [&](std::size_t cell, PairScratch<S>* scratch) {
    NeighbourBuffer<S>& buf = scratch->buffer;
    CandidateList<S>& list = scratch->list;
    CellBox<S> box;
    for (int d = 0; d < D; ++d) {
      box.lo[std::size_t(d)] = std::numeric_limits<S>::max();
      box.hi[std::size_t(d)] = std::numeric_limits<S>::lowest();
    }
    for (std::size_t k = groups.begin(cell); k < groups.end(cell); ++k) {
      const Vec<S, D> ghost = ghost_of(groups.order[k]);
      for (int d = 0; d < D; ++d) {
        box.lo[std::size_t(d)] = std::min(box.lo[std::size_t(d)], ghost[d]);
        box.hi[std::size_t(d)] = std::max(box.hi[std::size_t(d)], ghost[d]);
      }
    }
    set_reach<D>(box, R);
    Runs<S, D> runs;
    const int nruns = collect_runs(s, grid, grid.coords_of_linear(cell), runs);
    list.n = 0;
    append_runs(s, box, runs, nruns, std::array{RunGroup::fluid, RunGroup::ghost}, list);
    for (std::size_t k = groups.begin(cell); k < groups.end(cell); ++k) {
      const std::size_t b = groups.order[k];
      const Vec<S, D> ghost = ghost_of(b);
      GhostPartialSums<S> acc;
      buf.n = 0;
      gather_listed<S, D>(ghost[0], ghost[1], D == 3 ? ghost[D - 1] : S(0), list, r2max, buf,
                          [&] { add_ghost_neighbours<D>(kernel, rho, mass, buf, acc); });
      add_ghost_neighbours<D>(kernel, rho, mass, buf, acc);
      set_density(b, acc);
    }
  });
}

}  // namespace sph::detail
