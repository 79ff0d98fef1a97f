#pragma once
/// \file
/// The SPS pass: strain rate and sub-particle-scale stress of every fluid particle
/// (Dalrymple & Rogers 2006), before the fluid pass reads it. The velocity gradient
/// sum_b V_b (v_b - v_a) (x) grad_a W_ab is summed over fluid, boundary and ghost neighbours;
/// the viscosity component turns the strain rate into the stress (sps_stress), which is stored
/// divided by rho^2, as the momentum equation uses it.
#include <cmath>
#include <cstddef>
#include <sph/core/types.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/pair_loop.hpp>
#include <sph/solver/particle_store.hpp>

namespace sph::detail {

/// Writes s.tau for the fluid particles. R: interaction radius; mass: particle mass.
template <class Comp, class Store, std::floating_point S, int D>
void sps_pass(const Comp& c, Store& s, const CellGrid<S, D>& grid, S R, S mass) {
  const S r2max = R * R;
  const std::size_t nb = s.nb;
  const S* xs[3] = {s.x[0].data(), s.x[1].data(), s.x[D - 1].data()};
  const S* vs[3] = {s.v[0].data(), s.v[1].data(), s.v[D - 1].data()};
  const S* rho = s.rho.data();
  const auto& kernel = c.kernel;
  parallel_over_cells<S>(s.fluid_cells, [&](std::size_t cell, PairScratch<S>* scratch) {
    Runs<S, D> runs;
    const int nruns = collect_runs(s, grid, grid.coords_of_linear(cell), runs);
    NeighbourBuffer<S>& buf = scratch->buffer;
    CandidateList<S>& list = scratch->list;
    const std::size_t kb = s.fluid_bins.begin(cell), ke = s.fluid_bins.end(cell);
    list.n = 0;
    append_runs(s, cell_box(s, nb + kb, nb + ke, R), runs, nruns,
                std::array{RunGroup::fluid, RunGroup::boundary, RunGroup::ghost}, list);
    for (std::size_t k = kb; k < ke; ++k) {
      const std::size_t i = nb + k;
      const S vxi = vs[0][i], vyi = vs[1][i], vzi = D == 3 ? vs[2][i] : S(0);
      // G_ab = sum_b (m_b/rho_b) (v_b - v_a)_a (grad_a W)_b, accumulated without m.
      S g[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};
      auto sweep = [&] {
        // (the arrays' pointers copied into the sweep: read through the captured arrays, the
        // loads became hardware gathers, slower on this Zen 5 machine, docs/performance.md)
        const S* const vx = vs[0];
        const S* const vy = vs[1];
        const S* const vz = vs[2];
        const S* const rhoj = rho;
        S g0 = 0, g1 = 0, g2 = 0, g3 = 0, g4 = 0, g5 = 0, g6 = 0, g7 = 0, g8 = 0;
#pragma omp simd reduction(+ : g0, g1, g2, g3, g4, g5, g6, g7, g8)
        for (int q = 0; q < buf.n; ++q) {
          const std::size_t j = buf.j[q];
          const S f =
              kernel.grad_factor(std::sqrt(squared_distance<D>(buf.rx[q], buf.ry[q], buf.rz[q]))) /
              rhoj[j];
          const S wx = f * buf.rx[q], wy = f * buf.ry[q], wz = f * buf.rz[q];
          const S ux = vx[j] - vxi, uy = vy[j] - vyi;
          const S uz = D == 3 ? vz[j] - vzi : S(0);
          g0 += ux * wx;
          g1 += ux * wy;
          g2 += ux * wz;
          g3 += uy * wx;
          g4 += uy * wy;
          g5 += uy * wz;
          g6 += uz * wx;
          g7 += uz * wy;
          g8 += uz * wz;
        }
        const S add[9] = {g0, g1, g2, g3, g4, g5, g6, g7, g8};
        for (int q = 0; q < 9; ++q) g[q] += add[q];
        buf.n = 0;
      };
      buf.n = 0;
      gather_listed<S, D>(xs[0][i], xs[1][i], D == 3 ? xs[2][i] : S(0), list, r2max, buf, sweep);
      sweep();
      Mat<S, D> grad;
      for (int a = 0; a < D; ++a) {
        for (int b2 = 0; b2 < D; ++b2) grad(a, b2) = mass * g[3 * a + b2];
      }
      const Mat<S, D> strain = (grad + grad.transpose()) / 2;
      const Mat<S, D> tau = c.viscosity.sps_stress(strain, s.rho[i]) / (s.rho[i] * s.rho[i]);
      for (int q = 0; q < Store::tau_size; ++q) {
        const auto [r, col] = symmetric_index<D>(q);
        s.tau[i].c[q] = tau(r, col);
      }
    }
  });
}

}  // namespace sph::detail
