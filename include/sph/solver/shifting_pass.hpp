#pragma once
/// \file
/// The shifting pass: the concentration gradient and the divergence of position of every fluid
/// particle, summed over its fluid, boundary and ghost neighbours (ShiftSums), turned into a
/// displacement by the shifting law and added to the positions. The loop is here; the law is
/// the shifting component's (ShiftingLaw::displacement).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/shifting/concepts.hpp>
#include <sph/solver/pair_loop.hpp>
#include <vector>

namespace sph::detail {

/// Adds to sums the terms of the packed neighbours in buf: V_b grad_a W_ab and
/// -V_b r_ab . grad_a W_ab, with V_b = mass / rho_b.
template <class Kernel, std::floating_point S, int D>
inline void shift_pair_sums(const Kernel& kernel, const S* rho, S mass,
                            const NeighbourBuffer<S>& buf, ShiftSums<S, D>& sums) {
  S gx = 0, gy = 0, gz = 0, div = 0;
#pragma omp simd reduction(+ : gx, gy, gz, div)
  for (int k = 0; k < buf.n; ++k) {
    const S fv = kernel.grad_factor(std::sqrt(buf.r2[k])) * mass / rho[buf.j[k]];
    gx += fv * buf.rx[k];
    gy += fv * buf.ry[k];
    gz += fv * buf.rz[k];
    div -= fv * buf.r2[k];
  }
  sums.grad_c[0] += gx;
  sums.grad_c[1] += gy;
  if constexpr (D == 3) sums.grad_c[2] += gz;
  sums.div_r += div;
}

/// Computes the displacement of every fluid particle of s from its velocity and dt (into
/// shift, one array per axis, resized to the fluid count), then adds it to the positions.
/// Positions must be within skin/2 of where the last sort put them. R: interaction radius;
/// mass: particle mass.
template <class Shifting, class Kernel, class Store, std::floating_point S, int D>
void shifting_pass(const Shifting& shifting, const Kernel& kernel, Store& s,
                   const CellGrid<S, D>& grid, S R, S mass, S dt,
                   std::array<std::vector<S>, std::size_t(D)>& shift) {
  const std::size_t nb = s.nb, nf = s.nf, ghost0 = s.nb + s.nf;
  for (auto& c : shift) c.resize(nf);
  const S r2max = R * R;
  const S* sx = s.x[0].data();
  const S* sy = s.x[1].data();
  const S* sz = s.x[D - 1].data();
  const S* rho = s.rho.data();
  parallel_over_cells<S>(s.fluid_cells, [&](std::size_t cell, NeighbourBuffer<S>* buf) {
    Runs<S, D> runs;
    const int nruns = collect_runs(s, grid, grid.coords_of_linear(cell), runs);
    for (std::size_t k = s.fluid_bins.begin(cell); k < s.fluid_bins.end(cell); ++k) {
      const std::size_t i = nb + k;
      ShiftSums<S, D> sums;
      buf->n = 0;
      auto flush = [&] {
        shift_pair_sums(kernel, rho, mass, *buf, sums);
        buf->n = 0;
      };
      for_each_shifted_run(s, i, runs, nruns, [&](const Run<S, D>& run, S xi, S yi, S zi) {
        gather_within<S, D>(xi, yi, zi, sx, sy, sz, nb + run.fb, nb + run.fe, r2max, *buf, flush);
        gather_within<S, D>(xi, yi, zi, sx, sy, sz, ghost0 + run.gb, ghost0 + run.ge, r2max, *buf,
                            flush);
        gather_within<S, D>(xi, yi, zi, sx, sy, sz, run.bb, run.be, r2max, *buf, flush);
      });
      flush();
      S v2 = 0;
      for (int d = 0; d < D; ++d) v2 += s.v[std::size_t(d)][i] * s.v[std::size_t(d)][i];
      const Vec<S, D> dr = shifting.displacement(sums, std::sqrt(v2), dt);
      for (int d = 0; d < D; ++d) shift[std::size_t(d)][k] = dr[d];
    }
  });
  const std::ptrdiff_t n = std::ptrdiff_t(nf);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    for (std::size_t d = 0; d < std::size_t(D); ++d) {
      s.x[d][nb + std::size_t(k)] += shift[d][std::size_t(k)];
    }
  }
}

/// True if every fluid particle of s is within limit2 (a distance^2) of where the last sort
/// put it; false also where a displacement is not finite.
template <class Store, std::floating_point S>
bool within_moves(const Store& s, S limit2) {
  constexpr int D = int(Store::Vector::RowsAtCompileTime);
  for (std::size_t k = 0; k < s.nf; ++k) {
    S d2 = 0;
    for (int d = 0; d < D; ++d) {
      const S dd = s.x[std::size_t(d)][s.nb + k] - s.x_sorted[std::size_t(d)][k];
      d2 += dd * dd;
    }
    if (!(d2 <= limit2)) return false;
  }
  return true;
}

/// True if every fluid position of s is finite (a sort needs them so).
template <class Store>
bool finite_positions(const Store& s) {
  constexpr int D = int(Store::Vector::RowsAtCompileTime);
  for (int d = 0; d < D; ++d) {
    for (std::size_t k = 0; k < s.nf; ++k) {
      if (!std::isfinite(s.x[std::size_t(d)][s.nb + k])) return false;
    }
  }
  return true;
}

}  // namespace sph::detail
