// The distributed layer's exchanges, timed under mpirun on the MARIN particle set (the full
// tank at rest, marin_scene.hpp) cut into one piece per rank as MpiPartition cuts it:
//
//   mpirun -np 4 --oversubscribe build-mpi/bench/bench_exchange
//   mpirun -np 8 --oversubscribe build-mpi/bench/bench_exchange --benchmark_filter='dx_mm:30'
//
// Every rank runs every benchmark the same fixed number of iterations (the calls are
// collective); an iteration's time is the slowest rank's (MPI_MAX of each rank's MPI_Wtime
// interval, after a barrier), and rank 0 reports. Each benchmark runs both ways an exchange can
// go (the argument peers): 1, messages between neighbouring ranks only, as the solver sends
// them (Communicator::exchange with the halo routes' peers); 0, MPI_Alltoall of the counts and
// MPI_Alltoallv of the records, as the solver sent them before. Float records, as sph-dambreak's:
//   halo_build    exchange_halo of the 40-byte record (sort key, id, x, v, rho) of every own
//                 fluid particle to each rank whose halo holds its cell: what the redistribution
//                 at the start of each step sends
//   halo_refresh  one exchange of the 28-byte state (x, v, rho) of every own particle, fluid
//                 and boundary, that another rank holds a copy of, grouped by rank beforehand as
//                 the step's HaloPlan groups it: what each of a step's 3 or 4 refreshes sends
//   migrate       migration of every own fluid record after a random move of up to 0.3 dx along
//                 each axis (more than a step moves): the particles that change owner
// Counters: ranks; peers_max (the most peers of a rank); particles (the scene); received_max and
// bytes_received_max (the rank that receives most, per call); bytes_per_second
// (bytes_received_max over the time of a call).
#include <benchmark/benchmark.h>
#include <mpi.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <sph/distributed/decomposition.hpp>
#include <sph/distributed/exchange.hpp>
#include <sph/distributed/mpi.hpp>
#include <vector>

#include "../marin_scene.hpp"

namespace {

namespace dist = sph::distributed;
using bench_marin::D;
using bench_marin::S;

/// A fluid particle at the redistribution (MpiPartition's record, without history).
struct FluidRecord {
  std::uint64_t key;
  std::uint32_t id;
  S x[D], v[D], rho;
};
/// What a halo refresh sends of a particle.
struct State {
  S x[D], v[D], rho;
};

/// This rank's share of the MARIN set at dx: the decomposition, the own fluid records, and the
/// own particles' states grouped by the ranks whose halo holds them.
struct Share {
  dist::CurveDecomposition<S, D> dec;
  dist::HaloRoutes routes;
  std::vector<FluidRecord> own_fluid;
  std::vector<State> refresh;
  std::vector<std::size_t> refresh_offsets;
  std::size_t particles = 0;
};

Share share(const dist::Communicator& comm, double dx) {
  const auto& scene = bench_marin::marin(dx);
  const auto& grid = scene.grid;
  auto cell_of = [&](const sph::Vec<S, D>& x) {
    return grid.linear(grid.coords([&](int d) { return x[d]; }));
  };
  std::vector<std::uint32_t> fluid(grid.cell_count(), 0), boundary(grid.cell_count(), 0);
  for (const auto& x : scene.particles.fluid) ++fluid[cell_of(x)];
  for (const auto& x : scene.particles.boundary) ++boundary[cell_of(x)];
  dist::CurveDecomposition<S, D> dec(grid, dist::pair_loop_work(grid, fluid, boundary),
                                     comm.size());
  auto routes = dist::halo_routes(dec, comm.rank());
  Share out{std::move(dec), std::move(routes), {}, {}, {}, 0};
  out.particles = scene.particles.fluid.size() + scene.particles.boundary.size();
  std::vector<State> own_state;
  std::vector<std::size_t> own_cell;
  auto add_state = [&](const sph::Vec<S, D>& x, std::size_t cell) {
    State s{};
    for (int d = 0; d < D; ++d) s.x[d] = x[d];
    s.rho = S(1000);
    own_state.push_back(s);
    own_cell.push_back(cell);
  };
  for (std::size_t k = 0; k < scene.particles.boundary.size(); ++k) {
    const auto c = cell_of(scene.particles.boundary[k]);
    if (out.dec.owner(c) == comm.rank()) add_state(scene.particles.boundary[k], c);
  }
  for (std::size_t k = 0; k < scene.particles.fluid.size(); ++k) {
    const auto& x = scene.particles.fluid[k];
    const auto c = cell_of(x);
    if (out.dec.owner(c) != comm.rank()) continue;
    FluidRecord r{};
    r.key = (std::uint64_t(c) << 32) | std::uint64_t(k);
    r.id = std::uint32_t(k);
    for (int d = 0; d < D; ++d) r.x[d] = x[d];
    r.rho = S(1000);
    out.own_fluid.push_back(r);
    add_state(x, c);
  }
  std::vector<std::size_t> index(own_state.size());
  for (std::size_t i = 0; i < index.size(); ++i) index[i] = i;
  const auto grouped = dist::detail::group_by_destination<std::size_t>(
      index, comm.size(),
      [&](std::size_t i, auto&& emit) {
        for (const int q : out.routes.destinations(own_cell[i])) emit(q);
      },
      out.refresh_offsets);
  for (const auto i : grouped) out.refresh.push_back(own_state[i]);
  return out;
}

/// Times body() on every rank as one collective call: the slowest rank's time. Reports the
/// records and bytes the busiest receiver got per call.
template <class Body>
void time_collective(benchmark::State& state, const dist::Communicator& comm, const Share& s,
                     std::size_t record_bytes, Body&& body) {
  std::size_t received = 0;
  for (auto _ : state) {
    MPI_Barrier(comm.get());
    const double t0 = MPI_Wtime();
    received = body();
    state.SetIterationTime(comm.max(MPI_Wtime() - t0));
  }
  const auto most = comm.max(std::uint64_t(received));
  state.counters["ranks"] = comm.size();
  state.counters["peers_max"] = double(comm.max(std::uint64_t(s.routes.peers.size())));
  state.counters["particles"] = double(s.particles);
  state.counters["received_max"] = double(most);
  state.counters["bytes_received_max"] = double(most * record_bytes);
  state.counters["bytes_per_second"] = benchmark::Counter(
      double(most * record_bytes), benchmark::Counter::kIsIterationInvariantRate);
}

void halo_build(benchmark::State& state) {
  const dist::Communicator comm;
  const Share s = share(comm, double(state.range(0)) / 1000);
  const auto& grid = s.dec.grid();
  auto cell = [&](const FluidRecord& r) {
    return grid.linear(grid.coords([&](int d) { return r.x[d]; }));
  };
  const bool peers = state.range(1) == 1;
  time_collective(state, comm, s, sizeof(FluidRecord), [&] {
    std::vector<FluidRecord> halo;
    if (peers) {
      halo = dist::exchange_halo<FluidRecord>(comm, s.routes, s.own_fluid, cell);
    } else {
      std::vector<std::size_t> offsets;
      const auto grouped = dist::detail::group_by_destination<FluidRecord>(
          s.own_fluid, comm.size(),
          [&](const FluidRecord& r, auto&& emit) {
            for (const int q : s.routes.destinations(cell(r))) emit(q);
          },
          offsets);
      halo = comm.exchange<FluidRecord>(grouped, offsets);
    }
    benchmark::DoNotOptimize(halo.data());
    return halo.size();
  });
}

void halo_refresh(benchmark::State& state) {
  const dist::Communicator comm;
  const Share s = share(comm, double(state.range(0)) / 1000);
  const bool peers = state.range(1) == 1;
  time_collective(state, comm, s, sizeof(State), [&] {
    const auto copies = peers ? comm.exchange<State>(s.refresh, s.refresh_offsets, s.routes.peers)
                              : comm.exchange<State>(s.refresh, s.refresh_offsets);
    benchmark::DoNotOptimize(copies.data());
    return copies.size();
  });
}

void migrate(benchmark::State& state) {
  const dist::Communicator comm;
  const double dx = double(state.range(0)) / 1000;
  Share s = share(comm, dx);
  std::mt19937 rng(std::uint32_t(17 + comm.rank()));
  std::uniform_real_distribution<double> u(-0.3 * dx, 0.3 * dx);
  for (auto& r : s.own_fluid) {
    for (int d = 0; d < D; ++d) r.x[d] += S(u(rng));
  }
  const auto& grid = s.dec.grid();
  auto cell = [&](const FluidRecord& r) {
    return grid.linear(grid.coords([&](int d) { return r.x[d]; }));
  };
  std::size_t moved = 0;
  const bool peers = state.range(1) == 1;
  time_collective(state, comm, s, sizeof(FluidRecord), [&] {
    dist::ExchangeVolume sent;
    const auto owned =
        peers ? dist::migrate<FluidRecord>(comm, s.dec, s.routes, s.own_fluid, cell, &sent)
              : dist::migrate<FluidRecord>(comm, s.dec, s.own_fluid, cell, &sent);
    benchmark::DoNotOptimize(owned.data());
    moved = sent.records;
    return owned.size() - (s.own_fluid.size() - sent.records);  // arrived from other ranks
  });
  state.counters["moved_total"] = double(comm.sum(std::uint64_t(moved)));
}

/// Reports nothing: the ranks other than 0.
class Silent : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>&) override {}
};

}  // namespace

/// Every benchmark: dx 0.04, 0.03 and 0.02 m, each all-to-all (peers 0) and between peers
/// (peers 1), 20 iterations on every rank, the slowest rank's time.
void on_marin(benchmark::internal::Benchmark* b) {
  b->ArgNames({"dx_mm", "peers"})
      ->ArgsProduct({{40, 30, 20}, {0, 1}})
      ->Iterations(20)
      ->UseManualTime()
      ->Unit(benchmark::kMillisecond);
}

BENCHMARK(halo_build)->Apply(on_marin);
BENCHMARK(halo_refresh)->Apply(on_marin);
BENCHMARK(migrate)->Apply(on_marin);

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  benchmark::Initialize(&argc, argv);
  Silent silent;
  if (rank == 0) {
    benchmark::RunSpecifiedBenchmarks();
  } else {
    benchmark::RunSpecifiedBenchmarks(&silent);
  }
  benchmark::Shutdown();
  MPI_Finalize();
  return 0;
}
