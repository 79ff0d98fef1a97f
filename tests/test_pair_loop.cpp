/// detail::for_each_shifted_run, which leaves out the cells of a particle's stencil that cannot
/// hold a neighbour of it: over random particles sorted into cells and then moved by up to
/// skin/2 (as between two sorts), the candidates it visits give exactly the pairs within R, in
/// the same order, as the whole 3^D stencil does, and those are the pairs a brute-force search
/// finds (minimum image on periodic axes); and it visits fewer candidates. 2D and 3D, float and
/// double, without and with periodic axes.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <sph/solver/pair_loop.hpp>
#include <vector>

namespace {

/// What for_each_shifted_run and collect_runs read of a particle store: fluid particles only.
template <class S, int D>
struct FluidOnly {
  std::array<std::vector<S>, D> x;
  std::size_t nb = 0, nf = 0, ng = 0;
  sph::detail::CellBins fluid_bins, boundary_bins, ghost_bins;
};

template <class S, int D>
void narrowed_runs_keep_every_pair(std::array<bool, D> periodic, std::uint32_t seed) {
  const S R = S(0.1), skin = S(0.012);  // R = 2h and skin = 0.12 h, as at Courant number 0.2
  sph::Domain<S, D> domain;
  for (int d = 0; d < D; ++d) {
    domain.lo[d] = S(-0.3);
    domain.hi[d] = S(0.5) + S(0.07) * S(d);
    domain.periodic[std::size_t(d)] = periodic[std::size_t(d)];
  }
  const sph::CellGrid<S, D> grid(domain, R + skin);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const std::size_t n = D == 3 ? 3000 : 800;
  // sort positions, binned; then each particle moved by less than skin/2
  std::vector<std::array<S, D>> at_sort(n);
  FluidOnly<S, D> s;
  s.nf = n;
  s.fluid_bins.keys.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    for (int d = 0; d < D; ++d) {
      at_sort[k][std::size_t(d)] = S(domain.lo[d] + (domain.hi[d] - domain.lo[d]) * u(rng));
    }
    s.fluid_bins.keys[k] =
        std::uint32_t(grid.linear(grid.coords([&](int d) { return at_sort[k][std::size_t(d)]; })));
  }
  s.fluid_bins.sort(grid.cell_count());
  for (auto& c : s.x) c.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t from = s.fluid_bins.order[k];
    double move[D], norm = 0;
    for (int d = 0; d < D; ++d) {
      move[d] = 2 * u(rng) - 1;
      norm += move[d] * move[d];
    }
    const double length = 0.4999 * double(skin) * u(rng) / std::sqrt(norm);
    for (int d = 0; d < D; ++d) {
      s.x[std::size_t(d)][k] = at_sort[from][std::size_t(d)] + S(length * move[d]);
    }
  }
  const S r2max = R * R;
  auto r2_to = [&](std::size_t i, std::size_t j, const sph::Vec<S, D>& shift) {
    S r2 = 0;
    for (int d = 0; d < D; ++d) {
      const S r = s.x[std::size_t(d)][i] - shift[d] - s.x[std::size_t(d)][j];
      r2 += r * r;
    }
    return r2;
  };
  long whole_candidates = 0, narrowed_candidates = 0, pairs = 0;
  for (std::size_t cell = 0; cell < grid.cell_count(); ++cell) {
    if (s.fluid_bins.begin(cell) == s.fluid_bins.end(cell)) continue;
    const auto runs = sph::detail::collect_runs(s, grid, grid.coords_of_linear(cell), R);
    for (std::size_t i = s.fluid_bins.begin(cell); i < s.fluid_bins.end(cell); ++i) {
      std::vector<std::size_t> whole, narrowed;
      for (int r = 0; r < runs.count; ++r) {
        const sph::detail::Run<S, D> run = runs.runs[std::size_t(r)].whole();
        for (std::size_t j = run.fb; j < run.fe; ++j) {
          ++whole_candidates;
          if (r2_to(i, j, run.shift) < r2max) whole.push_back(j);
        }
      }
      sph::detail::for_each_shifted_run(s, i, runs, [&](const auto& run, S, S, S) {
        for (std::size_t j = run.fb; j < run.fe; ++j) {
          ++narrowed_candidates;
          if (r2_to(i, j, run.shift) < r2max) narrowed.push_back(j);
        }
      });
      REQUIRE(narrowed == whole);
      // brute force, minimum image along the periodic axes
      std::size_t within = 0;
      for (std::size_t j = 0; j < n; ++j) {
        S r2 = 0;
        for (int d = 0; d < D; ++d) {
          S r = s.x[std::size_t(d)][i] - s.x[std::size_t(d)][j];
          if (periodic[std::size_t(d)]) {
            const S period = domain.hi[d] - domain.lo[d];
            r -= period * std::round(r / period);
          }
          r2 += r * r;
        }
        within += r2 < r2max ? 1 : 0;
      }
      REQUIRE(whole.size() == within);
      pairs += long(within);
    }
  }
  CHECK(pairs > long(n));
  // in 3D about 26 % of the stencil's cells are left out on average (a uniform density)
  CHECK(double(narrowed_candidates) < (D == 3 ? 0.85 : 0.9) * double(whole_candidates));
}

}  // namespace

TEST_CASE("pair loop: the narrowed runs keep every pair within R, in order (3D)") {
  narrowed_runs_keep_every_pair<double, 3>({false, false, false}, 1);
  narrowed_runs_keep_every_pair<float, 3>({false, false, false}, 2);
  narrowed_runs_keep_every_pair<double, 3>({true, false, false}, 3);
  narrowed_runs_keep_every_pair<float, 3>({false, true, true}, 4);
  narrowed_runs_keep_every_pair<double, 3>({true, true, true}, 5);
}

TEST_CASE("pair loop: the narrowed runs keep every pair within R, in order (2D)") {
  narrowed_runs_keep_every_pair<double, 2>({false, false}, 6);
  narrowed_runs_keep_every_pair<float, 2>({true, false}, 7);
  narrowed_runs_keep_every_pair<double, 2>({true, true}, 8);
}
