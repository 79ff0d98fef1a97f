// Neighbour search microbenchmarks, single thread: sph::CellList (build, generic for_each_pair),
// the solver-style sorted cell sweep over SoA arrays, nanoflann's KD-tree and the O(N^2) brute
// force, on 3D uniform random points with about 60 neighbours per particle within the radius.
//
//   build/bench/bench_neighbour                              # full run, about 40 s of CPU
//   build/bench/bench_neighbour --benchmark_min_time=0.01    # quick run, about 11 s of CPU
//
// Results and their discussion: docs/neighbour-search.md.
//
// Counters: pairs_per_s counts the pair visits each loop makes (unordered pairs for
// for_each_pair and brute force, ordered pairs i->j for the sorted sweep and nanoflann, self
// excluded); unordered_per_s is the number of distinct neighbour pairs covered per second, the
// figure to compare across methods. neighbours is the mean neighbour count per particle.
#include <benchmark/benchmark.h>

#include <nanoflann.hpp>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#include <sph/neighbour/brute_force.hpp>
#include <sph/neighbour/cell_list.hpp>

#if defined(_OPENMP)
#define SPH_BENCH_SIMD_REDUCTION _Pragma("omp simd reduction(+ : acc)")
#else
#define SPH_BENCH_SIMD_REDUCTION
#endif

namespace {

constexpr double kNeighbours = 60.0;  // expected neighbours of an interior particle
constexpr double kRadius = 1.0;

/// Point-cloud adaptor for nanoflann over a vector of Eigen points.
template <class S>
struct Cloud {
  const std::vector<sph::Vec<S, 3>>* points;
  std::size_t kdtree_get_point_count() const { return points->size(); }
  S kdtree_get_pt(std::size_t i, std::size_t d) const { return (*points)[i][Eigen::Index(d)]; }
  template <class Box>
  bool kdtree_get_bbox(Box&) const {
    return false;
  }
};

template <class S>
using KdTree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<S, Cloud<S>>,
                                                   Cloud<S>, 3>;

/// A random uniform cloud in a cube sized for kNeighbours, with everything built from it.
template <class S>
struct Dataset {
  S radius = S(kRadius);
  sph::Domain<S, 3> domain;
  std::vector<sph::Vec<S, 3>> points;        // random order
  std::vector<sph::Vec<S, 3>> sorted_points;  // sorted by cell
  std::unique_ptr<sph::CellList<S, 3>> cells;
  // Solver layout: SoA coordinates sorted by cell, and each cell's first sorted index.
  std::vector<S> x, y, z;
  std::vector<std::uint32_t> starts;
  std::size_t unordered_pairs = 0;
  double ordered_pairs = -1;  // of the sorted sweeps, computed on first use

  explicit Dataset(std::size_t n) {
    const double volume = double(n) * (4.0 / 3.0) * std::numbers::pi * std::pow(kRadius, 3) / kNeighbours;
    const S side = S(std::cbrt(volume));
    domain.lo = sph::Vec<S, 3>::Zero();
    domain.hi = sph::Vec<S, 3>::Constant(side);
    std::mt19937_64 rng(12345 + n);
    std::uniform_real_distribution<double> u(0.0, double(side));
    points.resize(n);
    for (auto& p : points) p = sph::Vec<S, 3>(S(u(rng)), S(u(rng)), S(u(rng)));

    cells = std::make_unique<sph::CellList<S, 3>>(radius, domain);
    cells->build(points);
    const auto order = cells->order();
    for (std::size_t k = 0; k < n; ++k) {
      sorted_points.push_back(points[order[k]]);
      x.push_back(points[order[k]].x());
      y.push_back(points[order[k]].y());
      z.push_back(points[order[k]].z());
    }
    for (std::size_t c = 0; c <= cells->grid().cell_count(); ++c) {
      starts.push_back(std::uint32_t(cells->cell_begin(c)));
    }
    cells->for_each_pair([&](std::size_t, std::size_t, const sph::Vec<S, 3>&, S) { ++unordered_pairs; });
  }
};

template <class S>
Dataset<S>& dataset(std::size_t n) {
  static std::map<std::size_t, std::unique_ptr<Dataset<S>>> cache;
  auto& slot = cache[n];
  if (!slot) slot = std::make_unique<Dataset<S>>(n);
  return *slot;
}

/// Sets pairs_per_s (visits), unordered_per_s, items and the mean neighbour count.
template <class S>
void report(benchmark::State& state, const Dataset<S>& data, double visits_per_iteration) {
  const double iterations = double(state.iterations());
  state.counters["pairs_per_s"] =
      benchmark::Counter(visits_per_iteration * iterations, benchmark::Counter::kIsRate);
  state.counters["unordered_per_s"] =
      benchmark::Counter(double(data.unordered_pairs) * iterations, benchmark::Counter::kIsRate);
  state.counters["neighbours"] = 2.0 * double(data.unordered_pairs) / double(data.points.size());
  state.SetItemsProcessed(std::int64_t(visits_per_iteration * iterations));
}

// (a) CellList::build: bin, counting sort, copy positions (fixed, non-periodic domain).
template <class S>
void BM_CellListBuild(benchmark::State& state) {
  const auto& data = dataset<S>(std::size_t(state.range(0)));
  sph::CellList<S, 3> cells(data.radius, data.domain);
  for (auto _ : state) {
    cells.build(data.points);
    benchmark::DoNotOptimize(cells.order().data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["particles_per_s"] =
      benchmark::Counter(double(state.iterations()) * double(state.range(0)), benchmark::Counter::kIsRate);
}

// (b) The generic CellList::for_each_pair: each unordered pair once, Eigen AoS + callback.
template <class S>
void BM_CellListForEachPair(benchmark::State& state) {
  const auto& data = dataset<S>(std::size_t(state.range(0)));
  std::size_t pairs = 0;
  for (auto _ : state) {
    pairs = 0;
    S acc = 0;
    data.cells->for_each_pair([&](std::size_t, std::size_t, const sph::Vec<S, 3>&, S r2) {
      ++pairs;
      acc += r2;
    });
    benchmark::DoNotOptimize(acc);
  }
  report(state, data, double(pairs));
}

/// Calls f(first_sorted, end_sorted, shift) for the 9 rows of cells around cell c.
template <class S, class F>
void for_each_row(const Dataset<S>& data, std::size_t c, F&& f) {
  const auto& grid = data.cells->grid();
  grid.for_each_neighbour_run(grid.coords_of_linear(c),
                              [&](std::size_t first, std::size_t last, const sph::Vec<S, 3>& shift) {
                                f(std::size_t(data.starts[first]), std::size_t(data.starts[last + 1]), shift);
                              });
}

/// Ordered pair visits (i -> j, j != i, r2 < R^2) of the sorted sweeps, counted once, untimed.
template <class S>
double ordered_visits(Dataset<S>& data) {
  if (data.ordered_pairs >= 0) return data.ordered_pairs;
  std::size_t count = 0;
  const S r2max = data.radius * data.radius;
  for (std::size_t c = 0; c < data.cells->grid().cell_count(); ++c) {
    for_each_row(data, c, [&](std::size_t jb, std::size_t je, const sph::Vec<S, 3>& shift) {
      for (std::size_t i = data.starts[c]; i < data.starts[c + 1]; ++i) {
        for (std::size_t j = jb; j < je; ++j) {
          const S dx = data.x[i] - (data.x[j] + shift.x()), dy = data.y[i] - (data.y[j] + shift.y()),
                  dz = data.z[i] - (data.z[j] + shift.z());
          count += (i != j && dx * dx + dy * dy + dz * dz < r2max) ? 1 : 0;
        }
      }
    });
  }
  data.ordered_pairs = double(count);
  return data.ordered_pairs;
}

// (c) The solver's loop: particles sorted by cell in SoA arrays; for each cell, the 9 rows of
// 3 consecutive cells from CellGrid::for_each_neighbour_run, each a contiguous inner loop that
// vectorises, accumulating a kernel-like sum (R^2 - r^2 for r < R). Visits each ordered pair
// (i, j) and (j, i), half of which a symmetric update would skip, and the self pair (r2 = 0).
template <class S>
void BM_SortedCellSweep(benchmark::State& state) {
  auto& data = dataset<S>(std::size_t(state.range(0)));
  const S r2max = data.radius * data.radius;
  const S* __restrict xs = data.x.data();
  const S* __restrict ys = data.y.data();
  const S* __restrict zs = data.z.data();
  const std::size_t cell_count = data.cells->grid().cell_count();
  for (auto _ : state) {
    S acc = 0;
    for (std::size_t c = 0; c < cell_count; ++c) {
      const std::size_t ib = data.starts[c], ie = data.starts[c + 1];  // size_t: no gathers
      if (ib == ie) continue;
      for_each_row(data, c, [&](std::size_t jb, std::size_t je, const sph::Vec<S, 3>& shift) {
        for (std::size_t i = ib; i < ie; ++i) {
          const S xi = xs[i] - shift.x(), yi = ys[i] - shift.y(), zi = zs[i] - shift.z();
          SPH_BENCH_SIMD_REDUCTION
          for (std::size_t j = jb; j < je; ++j) {
            const S dx = xi - xs[j], dy = yi - ys[j], dz = zi - zs[j];
            const S r2 = dx * dx + dy * dy + dz * dz;
            acc += r2 < r2max ? r2max - r2 : S(0);
          }
        }
      });
    }
    benchmark::DoNotOptimize(acc);
  }
  report(state, data, ordered_visits(data));
}

// (c') The same sweep with the 9 rows of a cell first copied (shift applied) into one
// contiguous candidate buffer, so that each particle of the cell runs one long vector loop of
// about 27 * 14 candidates instead of 9 short ones: the loop overhead, the vector remainder
// and the horizontal reduction are paid once per particle instead of 9 times.
template <class S>
void BM_SortedCellSweepBuffered(benchmark::State& state) {
  auto& data = dataset<S>(std::size_t(state.range(0)));
  const S r2max = data.radius * data.radius;
  const S* __restrict xs = data.x.data();
  const S* __restrict ys = data.y.data();
  const S* __restrict zs = data.z.data();
  const std::size_t cell_count = data.cells->grid().cell_count();
  std::vector<S> bx, by, bz;
  std::vector<S> sums(data.points.size());
  for (auto _ : state) {
    for (std::size_t c = 0; c < cell_count; ++c) {
      const std::size_t ib = data.starts[c], ie = data.starts[c + 1];
      if (ib == ie) continue;
      std::size_t m = 0;
      for_each_row(data, c, [&](std::size_t jb, std::size_t je, const sph::Vec<S, 3>& shift) {
        if (bx.size() < m + (je - jb)) {
          bx.resize(2 * (m + (je - jb)));
          by.resize(bx.size());
          bz.resize(bx.size());
        }
        S* __restrict qx = bx.data() + m;
        S* __restrict qy = by.data() + m;
        S* __restrict qz = bz.data() + m;
        for (std::size_t j = jb; j < je; ++j) {
          qx[j - jb] = xs[j] + shift.x();
          qy[j - jb] = ys[j] + shift.y();
          qz[j - jb] = zs[j] + shift.z();
        }
        m += je - jb;
      });
      const S* __restrict px = bx.data();
      const S* __restrict py = by.data();
      const S* __restrict pz = bz.data();
      for (std::size_t i = ib; i < ie; ++i) {
        const S xi = xs[i], yi = ys[i], zi = zs[i];
        S acc = 0;
        SPH_BENCH_SIMD_REDUCTION
        for (std::size_t j = 0; j < m; ++j) {
          const S dx = xi - px[j], dy = yi - py[j], dz = zi - pz[j];
          const S r2 = dx * dx + dy * dy + dz * dz;
          acc += r2 < r2max ? r2max - r2 : S(0);
        }
        sums[i] = acc;
      }
    }
    benchmark::DoNotOptimize(sums.data());
    benchmark::ClobberMemory();
  }
  report(state, data, ordered_visits(data));
}

// (d) nanoflann KD-tree: build, then a radius search around every point.
template <class S>
void BM_NanoflannBuild(benchmark::State& state) {
  const auto& data = dataset<S>(std::size_t(state.range(0)));
  const Cloud<S> cloud{&data.points};
  for (auto _ : state) {
    KdTree<S> tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
    benchmark::DoNotOptimize(&tree);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * state.range(0));
  state.counters["particles_per_s"] =
      benchmark::Counter(double(state.iterations()) * double(state.range(0)), benchmark::Counter::kIsRate);
}

/// Radius searches around every point of `points` (random order or sorted by cell).
template <class S>
void nanoflann_radius(benchmark::State& state, bool cell_order) {
  const auto& data = dataset<S>(std::size_t(state.range(0)));
  const auto& points = cell_order ? data.sorted_points : data.points;
  const Cloud<S> cloud{&points};
  const KdTree<S> tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10));
  const S r2 = data.radius * data.radius;  // L2_Simple_Adaptor works with squared distances
  const nanoflann::SearchParams params(32, 0.0f, /*sorted=*/false);
  std::vector<std::pair<std::uint32_t, S>> matches;
  matches.reserve(256);
  std::size_t visits = 0;
  for (auto _ : state) {
    std::size_t count = 0;
    S acc = 0;
    for (const auto& p : points) {
      tree.radiusSearch(p.data(), r2, matches, params);
      count += matches.size() - 1;  // the point itself
      for (const auto& m : matches) acc += r2 - m.second;
    }
    benchmark::DoNotOptimize(acc);
    visits = count;
  }
  report(state, data, double(visits));
}

/// Tree built over, and queries in, cell order: the same memory locality as the cell sweeps.
template <class S>
void BM_NanoflannRadius(benchmark::State& state) {
  nanoflann_radius<S>(state, true);
}

/// Tree built over, and queries in, the random generation order: cache misses dominate at
/// large N (about 11 s per sweep at N = 1e6, so registered only up to 1e5).
template <class S>
void BM_NanoflannRadiusRandomOrder(benchmark::State& state) {
  nanoflann_radius<S>(state, false);
}

// (e) BruteForce::for_each_pair, O(N^2).
template <class S>
void BM_BruteForcePairs(benchmark::State& state) {
  const auto& data = dataset<S>(std::size_t(state.range(0)));
  sph::BruteForce<S, 3> brute(data.radius);
  brute.build(data.points);
  std::size_t pairs = 0;
  for (auto _ : state) {
    pairs = 0;
    S acc = 0;
    brute.for_each_pair([&](std::size_t, std::size_t, const sph::Vec<S, 3>&, S r2) {
      ++pairs;
      acc += r2;
    });
    benchmark::DoNotOptimize(acc);
  }
  report(state, data, double(pairs));
}

void sizes(benchmark::internal::Benchmark* b) {
  b->Arg(10'000)->Arg(100'000)->Arg(1'000'000)->Unit(benchmark::kMillisecond);
}

}  // namespace

BENCHMARK_TEMPLATE(BM_CellListBuild, float)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_CellListBuild, double)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_CellListForEachPair, float)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_CellListForEachPair, double)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_SortedCellSweep, float)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_SortedCellSweep, double)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_SortedCellSweepBuffered, float)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_SortedCellSweepBuffered, double)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_NanoflannBuild, float)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_NanoflannBuild, double)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_NanoflannRadius, float)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_NanoflannRadius, double)->Apply(sizes);
BENCHMARK_TEMPLATE(BM_NanoflannRadiusRandomOrder, float)
    ->Arg(10'000)->Arg(100'000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BruteForcePairs, float)->Arg(10'000)->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(BM_BruteForcePairs, double)->Arg(10'000)->Unit(benchmark::kMillisecond);

BENCHMARK_MAIN();
