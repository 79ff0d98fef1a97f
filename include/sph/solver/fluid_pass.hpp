#pragma once
/// \file
/// The fluid pass: accelerations, density rates and transport (drift) velocities of every
/// fluid particle, its shifting sums when shifting is composed, and the maxima the time step
/// and the monitor need. The loop driver; the per-pair body is fluid_pair.hpp.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/fluid_pair.hpp>
#include <sph/solver/pair_loop.hpp>

namespace sph::detail {

/// What the fluid pass found besides the rates.
template <std::floating_point S>
struct FluidPassResult {
  S amax2 = 0;                               ///< largest |a|^2
  S mu_max = 0;                              ///< largest |h v_ab . r_ab / (r_ab^2 + eta^2)|
  S vmax2 = 0;                               ///< largest |v|^2 or |drift|^2
  S r2_min = std::numeric_limits<S>::max();  ///< smallest pair distance^2
  std::size_t closest = 0;                   ///< the fluid particle that has it
  double pairs = 0;                          ///< pairs within R visited
};

/// Runs the fluid pass over s with components c; writes s.a, s.drho (and s.drift, and
/// s.shift_sums by fluid index).
/// R: interaction radius; mass: particle mass; h: smoothing length; g: gravity.
template <class Comp, class Store, std::floating_point S, int D>
FluidPassResult<S> fluid_pass(const Comp& c, Store& s, const CellGrid<S, D>& grid, S R, S mass, S h,
                              const Vec<S, D>& g) {
  const auto src = source(s);
  const std::size_t nb = s.nb;
  FluidPassResult<S> result;
  const std::ptrdiff_t nc = std::ptrdiff_t(s.fluid_cells.size());
  const S r2max = R * R;
  // (unused without OpenMP)
  [[maybe_unused]] const int chunk = cells_per_chunk(s.fluid_cells.size());
  if constexpr (Store::has_shifting) {
    for (auto& c : s.shift_sums) c.resize(s.nf);
  }
#pragma omp parallel
  {
    S t_amax2 = 0, t_mu = 0, t_v2 = 0, t_r2 = std::numeric_limits<S>::max();
    double t_pairs = 0;
    NeighbourBuffer<S> fluid_buf, bound_buf;
    CandidateList<S> fluid_list, bound_list;
    std::size_t t_closest = 0;
#pragma omp for schedule(dynamic, chunk) nowait
    for (std::ptrdiff_t ci = 0; ci < nc; ++ci) {
      const std::size_t cell = s.fluid_cells[std::size_t(ci)];
      Runs<S, D> runs;
      const int nruns = collect_runs(s, grid, grid.coords_of_linear(cell), runs);
      const std::size_t kb = s.fluid_bins.begin(cell), ke = s.fluid_bins.end(cell);
      const CellBox<S> box = cell_box(s, nb + kb, nb + ke, R);
      fluid_list.n = 0;
      bound_list.n = 0;
      append_runs(s, box, runs, nruns, std::array{RunGroup::fluid, RunGroup::ghost}, fluid_list);
      append_runs(s, box, runs, nruns, std::array{RunGroup::boundary}, bound_list);
      const S* sx = src.x[0];
      const S* sy = src.x[1];
      const S* sz = src.x[D - 1];
      for (std::size_t k = kb; k < ke; ++k) {
        const std::size_t i = nb + k;
        FluidSums<S> sums;
        fluid_buf.n = 0;
        bound_buf.n = 0;
        auto flush_fluid = [&] {
          fluid_pair_sums<true>(c, s, h, i, src, fluid_buf, sums);
          fluid_buf.n = 0;
        };
        auto flush_bound = [&] {
          fluid_pair_sums<false>(c, s, h, i, src, bound_buf, sums);
          bound_buf.n = 0;
        };
        const S xi = sx[i], yi = sy[i], zi = D == 3 ? sz[i] : S(0);
        gather_listed<S, D>(xi, yi, zi, fluid_list, r2max, fluid_buf, flush_fluid);
        gather_listed<S, D>(xi, yi, zi, bound_list, r2max, bound_buf, flush_bound);
        fluid_pair_sums<true>(c, s, h, i, src, fluid_buf, sums);
        fluid_pair_sums<false>(c, s, h, i, src, bound_buf, sums);
        const S acc[3] = {mass * sums.ax + g[0], mass * sums.ay + g[1],
                          D == 3 ? mass * sums.az + g[D - 1] : S(0)};
        s.a[0][i] = acc[0];
        s.a[1][i] = acc[1];
        if constexpr (D == 3) s.a[2][i] = acc[2];
        s.drho[i] = mass * sums.dr;
        if constexpr (Store::has_xsph) {
          const auto& t = c.transport;
          s.drift[0][i] = t.drift(s.v[0][i], mass, sums.xx);
          s.drift[1][i] = t.drift(s.v[1][i], mass, sums.xy);
          if constexpr (D == 3) s.drift[2][i] = t.drift(s.v[2][i], mass, sums.xz);
        }
        if constexpr (Store::has_shifting) {
          s.shift_sums[0][k] = mass * sums.cx;
          s.shift_sums[1][k] = mass * sums.cy;
          if constexpr (D == 3) s.shift_sums[2][k] = mass * sums.cz;
          s.shift_sums[D][k] = mass * sums.div;
        }
        t_amax2 = std::max(t_amax2, acc[0] * acc[0] + acc[1] * acc[1] + acc[2] * acc[2]);
        t_mu = std::max(t_mu, sums.mu_max);
        // Particles move with the drift velocity (v itself without a transport term).
        S v2 = 0, drift2 = 0;
        for (int d = 0; d < D; ++d) {
          v2 += s.v[std::size_t(d)][i] * s.v[std::size_t(d)][i];
          if constexpr (Store::has_xsph)
            drift2 += s.drift[std::size_t(d)][i] * s.drift[std::size_t(d)][i];
        }
        t_v2 = std::max(t_v2, std::max(v2, drift2));
        if (sums.r2_min < t_r2) {
          t_r2 = sums.r2_min;
          t_closest = i;
        }
        t_pairs += double(sums.pairs);
      }
    }
#pragma omp critical(sph_fluid_pass_reduce)
    {
      result.amax2 = std::max(result.amax2, t_amax2);
      result.mu_max = std::max(result.mu_max, t_mu);
      result.vmax2 = std::max(result.vmax2, t_v2);
      if (t_r2 < result.r2_min || (t_r2 == result.r2_min && t_closest < result.closest)) {
        result.r2_min = t_r2;
        result.closest = t_closest;
      }
      result.pairs += t_pairs;
    }
  }
  return result;
}

}  // namespace sph::detail
