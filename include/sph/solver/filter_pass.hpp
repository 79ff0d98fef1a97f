#pragma once
/// \file
/// The filter pass: re-initialises the density of every fluid particle from a kernel-weighted
/// sum over its fluid, boundary and ghost neighbours. The loop is here; what is summed and how
/// the density follows from the sums is the filter component's (DensityFilter: Sums, add,
/// density), so a new filter is a new header, not a change to the solver.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sph/density/concepts.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/pair_loop.hpp>
#include <utility>

namespace sph::detail {

/// Replaces the fluid densities of s by filter's; returns the number of particles where the
/// filter fell back to a lower order. Positions must be within skin/2 of where the last sort
/// put them, which holds between steps. R: interaction radius; h: smoothing length; mass:
/// particle mass.
template <int D, class Filter, class Kernel, class Store, std::floating_point S>
long filter_pass(const Filter& filter, const Kernel& kernel, Store& s, const CellGrid<S, D>& grid,
                 S R, S h, S mass) {
  using Sums = typename Filter::template Sums<D>;
  const S r2max = R * R;
  const std::size_t nb = s.nb, nf = s.nf, ng = s.ng;
  s.scratch.resize(nf);
  long fallbacks = 0;
  const std::ptrdiff_t nc = std::ptrdiff_t(s.fluid_cells.size());
#pragma omp parallel for schedule(dynamic, 8) reduction(+ : fallbacks)
  for (std::ptrdiff_t ci = 0; ci < nc; ++ci) {
    const std::size_t cell = s.fluid_cells[std::size_t(ci)];
    const auto coords = grid.coords_of_linear(cell);
    for (std::size_t k = s.fluid_bins.begin(cell); k < s.fluid_bins.end(cell); ++k) {
      const std::size_t i = nb + k;
      Sums sums{};
      auto sum_group = [&](const CellBins& bins, std::size_t offset) {
        grid.for_each_neighbour_run(coords, [&](std::size_t first, std::size_t last,
                                                const Vec<S, D>& shift) {
          for (std::size_t jj = bins.begin(first); jj < bins.end(last); ++jj) {
            const std::size_t j = offset + jj;
            FilterPair<D> pair;
            double r2 = 0;
            for (int d = 0; d < D; ++d) {
              pair.r_over_h[d] = double(s.x[std::size_t(d)][i] - s.x[std::size_t(d)][j] - shift[d]);
              r2 += pair.r_over_h[d] * pair.r_over_h[d];
            }
            if (r2 >= double(r2max)) continue;
            pair.r_over_h /= double(h);
            pair.w = double(kernel.w(S(std::sqrt(r2))));
            pair.volume = double(mass) / double(s.rho[j]);
            pair.mass = double(mass);
            filter.add(sums, pair);
          }
        });
      };
      sum_group(s.fluid_bins, nb);
      if (nb > 0) sum_group(s.boundary_bins, 0);
      if (ng > 0) sum_group(s.ghost_bins, nb + nf);
      const FilteredDensity result = filter.density(std::as_const(sums), double(s.rho[i]));
      if (result.fell_back) ++fallbacks;
      s.scratch[k] = S(result.rho);
    }
  }
  std::copy(s.scratch.begin(), s.scratch.begin() + std::ptrdiff_t(nf),
            s.rho.begin() + std::ptrdiff_t(nb));
  return fallbacks;
}

}  // namespace sph::detail
