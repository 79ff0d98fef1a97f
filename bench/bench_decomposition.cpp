// The distributed layer's decomposition on the MARIN dam-break particle set (the full tank, at
// rest, as sph-dambreak builds it): how much each rank would own and receive as halo, for 2 to
// 256 ranks at dx = 0.04, 0.03 and 0.02 m, and the time to compute a decomposition (the
// computing part of a re-balance: cell counts, work, Hilbert keys, cuts). No MPI needed: the
// volumes follow from the decomposition alone (docs/scaling.md turns them into a projection).
//
//   build/bench/bench_decomposition
//   build/bench/bench_decomposition --benchmark_filter='dx_mm:20'
//
// Counters (per rank; "max" is the largest rank, the one the others wait for):
//   particles            particles in the scene, fluid and boundary
//   own_max, own_mean    particles a rank owns
//   halo_max, halo_mean  copies a rank receives (fluid and boundary in the stencils of its cells)
//   halo_fluid_max       the fluid among them (what a redistribution sends)
//   neighbours_max       ranks a rank receives from
//   bytes_per_step_max   bytes a rank receives in one symplectic step in float: 3 refreshes of
//                        28 bytes per copy (x, v, rho), 40 bytes per fluid copy at the
//                        redistribution, 4 bytes per copy for the refresh plan, and with mdbc
//                        2 density refreshes of 4 bytes per boundary copy (migration itself,
//                        a few particles a step, not counted)
//   imbalance            largest work over the mean
//   far_extra_max        with mdbc = 1 (the particle set of --boundary mdbc): the halo copies
//                        that mDBC's ghost nodes add to a rank's 3^D halo (FarRead), largest
//                        rank; 0 means the plain halo already held every ghost node's support
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstdint>
#include <map>
#include <set>
#include <sph/distributed/decomposition.hpp>
#include <sph/sph.hpp>
#include <vector>

#include "marin_scene.hpp"

namespace {

using bench_marin::D;
using bench_marin::marin;
using bench_marin::S;
using bench_marin::Scene;

void decomposition(benchmark::State& state) {
  const double dx = double(state.range(0)) / 1000;
  const int ranks = int(state.range(1));
  const bool mdbc = state.range(2) != 0;
  const Scene& scene = marin(dx, mdbc);
  const auto far_reads =
      mdbc ? sph::distributed::ghost_node_reads<S, D>(scene.grid, scene.particles.boundary,
                                                      scene.particles.boundary_ghost_offset)
           : std::vector<sph::distributed::FarRead>{};
  const auto& grid = scene.grid;
  std::vector<std::uint32_t> fluid(grid.cell_count()), boundary(grid.cell_count());
  auto cell_of = [&](const sph::Vec<S, D>& x) {
    return grid.linear(grid.coords([&](int d) { return x[d]; }));
  };
  std::vector<double> work;
  for (auto _ : state) {
    std::fill(fluid.begin(), fluid.end(), 0u);
    std::fill(boundary.begin(), boundary.end(), 0u);
    for (const auto& x : scene.particles.fluid) ++fluid[cell_of(x)];
    for (const auto& x : scene.particles.boundary) ++boundary[cell_of(x)];
    work = sph::distributed::pair_loop_work(grid, fluid, boundary);
    const sph::distributed::CurveDecomposition<S, D> dec(grid, work, ranks, far_reads);
    benchmark::DoNotOptimize(dec.owner(0));
  }
  const sph::distributed::CurveDecomposition<S, D> dec(grid, work, ranks, far_reads);
  const sph::distributed::CurveDecomposition<S, D> plain(grid, work, ranks);
  double own_max = 0, own_sum = 0, halo_max = 0, halo_sum = 0, halo_fluid_max = 0;
  double neighbours_max = 0, bytes_max = 0, far_extra_max = 0;
  for (int r = 0; r < ranks; ++r) {
    double own = 0, halo = 0, halo_fluid = 0, plain_halo = 0;
    for (const auto c : plain.halo_cells(r)) plain_halo += fluid[c] + boundary[c];
    for (const auto c : dec.cells_of(r)) own += fluid[c] + boundary[c];
    std::set<int> senders;
    for (const auto c : dec.halo_cells(r)) {
      halo += fluid[c] + boundary[c];
      halo_fluid += fluid[c];
      senders.insert(dec.owner(c));
    }
    own_max = std::max(own_max, own);
    own_sum += own;
    halo_max = std::max(halo_max, halo);
    halo_sum += halo;
    halo_fluid_max = std::max(halo_fluid_max, halo_fluid);
    neighbours_max = std::max(neighbours_max, double(senders.size()));
    // one per evaluation, 2 a step, of the boundary copies' densities
    const double density_refreshes = mdbc ? 2 * 4 * (halo - halo_fluid) : 0;
    bytes_max = std::max(bytes_max, 3 * 28 * halo + 40 * halo_fluid + 4 * halo + density_refreshes);
    far_extra_max = std::max(far_extra_max, halo - plain_halo);
  }
  state.counters["particles"] =
      double(scene.particles.fluid.size() + scene.particles.boundary.size());
  state.counters["own_max"] = own_max;
  state.counters["own_mean"] = own_sum / ranks;
  state.counters["halo_max"] = halo_max;
  state.counters["halo_mean"] = halo_sum / ranks;
  state.counters["halo_fluid_max"] = halo_fluid_max;
  state.counters["neighbours_max"] = neighbours_max;
  state.counters["bytes_per_step_max"] = bytes_max;
  state.counters["imbalance"] = sph::distributed::imbalance(dec.work_per_rank(work));
  state.counters["far_extra_max"] = far_extra_max;
}

}  // namespace

BENCHMARK(decomposition)
    ->ArgNames({"dx_mm", "ranks", "mdbc"})
    ->ArgsProduct({{40, 30, 20}, {2, 4, 8, 16, 64, 256}, {0, 1}})
    ->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
