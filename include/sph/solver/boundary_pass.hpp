#pragma once
/// \file
/// The boundary pass: the density rate of every boundary particle from its fluid neighbours
/// (and their mirror ghosts), for boundary treatments that evolve density. The per-pair term
/// is the boundary component's density_rate(BoundaryPair); this file sums it.
#include <cmath>
#include <cstddef>
#include <sph/boundary/concepts.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/pair_loop.hpp>

namespace sph::detail {

/// Writes s.drho for the boundary particles [0, nb). R: interaction radius; mass: particle mass.
template <class Comp, class Store, std::floating_point S, int D>
void boundary_pass(const Comp& c, Store& s, const CellGrid<S, D>& grid, S R, S mass) {
  const S* fx = s.x[0].data();
  const S* fy = s.x[1].data();
  const S* fz = s.x[D - 1].data();
  const S* fvx = s.v[0].data();
  const S* fvy = s.v[1].data();
  const S* fvz = s.v[D - 1].data();
  const auto& kernel = c.kernel;
  const auto& boundary = c.boundary;
  const S r2max = R * R;
  parallel_over_cells<S>(s.boundary_cells, [&](std::size_t cell, PairScratch<S>* scratch) {
    Runs<S, D> runs;
    const int nruns = collect_runs(s, grid, grid.coords_of_linear(cell), runs);
    NeighbourBuffer<S>& buf = scratch->buffer;
    CandidateList<S>& list = scratch->list;
    const std::size_t ib = s.boundary_bins.begin(cell), ie = s.boundary_bins.end(cell);
    list.n = 0;
    append_runs(s, cell_box(s, ib, ie, R), runs, nruns,
                std::array{RunGroup::fluid, RunGroup::ghost}, list);
    auto sweep = [&](S& dr) {
      // (the pointers copied into the sweep: read through the lambda's captures, the loads
      // became hardware gathers, slower on this Zen 5 machine, docs/performance.md)
      const S* const vx = fvx;
      const S* const vy = fvy;
      const S* const vz = fvz;
#pragma omp simd reduction(+ : dr)
      for (int k = 0; k < buf.n; ++k) {
        const std::size_t j = buf.j[k];
        const S fac =
            kernel.grad_factor(std::sqrt(squared_distance<D>(buf.rx[k], buf.ry[k], buf.rz[k])));
        const S vzr = D == 3 ? vz[j] * buf.rz[k] : S(0);
        // v_ab . r_ab with v_a = 0: boundary particles do not move.
        const S vr = -(vx[j] * buf.rx[k] + vy[j] * buf.ry[k] + vzr);
        dr += boundary.density_rate(BoundaryPair<S>{vr, fac});
      }
      buf.n = 0;
    };
    for (std::size_t i = ib; i < ie; ++i) {
      S dr = 0;
      buf.n = 0;
      gather_listed<S, D>(fx[i], fy[i], D == 3 ? fz[i] : S(0), list, r2max, buf,
                          [&] { sweep(dr); });
      sweep(dr);
      s.drho[i] = mass * dr;
    }
  });
}

}  // namespace sph::detail
