/// Throughput of kernel evaluation (evaluations per second) over an array of distances, for W
/// alone and for W together with the gradient factor.
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sph/kernel/cubic_spline.hpp"
#include "sph/kernel/wendland_c2.hpp"
#include "sph/kernel/wendland_c4.hpp"

namespace {

/// Number of distances per sweep: 4096 values fit in L1 cache, so compute is measured.
constexpr std::size_t distance_count = 4096;

/// Evenly spaced distances covering [0, support radius].
template <class K>
std::vector<typename K::scalar_type> distances_over_support(const K& kernel) {
  using S = typename K::scalar_type;
  std::vector<S> r(distance_count);
  for (std::size_t i = 0; i < distance_count; ++i) {
    r[i] = kernel.support_radius() * static_cast<S>(i) / static_cast<S>(distance_count - 1);
  }
  return r;
}

/// A kernel whose smoothing length the compiler cannot see, so nothing is constant-folded.
template <class K>
K opaque_kernel() {
  volatile double smoothing_length = 0.1;
  return K(static_cast<typename K::scalar_type>(smoothing_length));
}

template <class K>
void BM_KernelValue(benchmark::State& state) {
  const K kernel = opaque_kernel<K>();
  const auto r = distances_over_support(kernel);
  std::vector<typename K::scalar_type> w(r.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      w[i] = kernel.w(r[i]);
    }
    benchmark::DoNotOptimize(w.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(r.size()));
}

template <class K>
void BM_KernelValueAndGradFactor(benchmark::State& state) {
  const K kernel = opaque_kernel<K>();
  const auto r = distances_over_support(kernel);
  std::vector<typename K::scalar_type> w(r.size());
  std::vector<typename K::scalar_type> grad_factor(r.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < r.size(); ++i) {
      w[i] = kernel.w(r[i]);
      grad_factor[i] = kernel.grad_factor(r[i]);
    }
    benchmark::DoNotOptimize(w.data());
    benchmark::DoNotOptimize(grad_factor.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(r.size()));
}

}  // namespace

BENCHMARK_TEMPLATE(BM_KernelValue, sph::CubicSpline<float, 2>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::CubicSpline<float, 3>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::CubicSpline<double, 2>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::CubicSpline<double, 3>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::WendlandC2<float, 2>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::WendlandC2<float, 3>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::WendlandC2<double, 2>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::WendlandC2<double, 3>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::WendlandC4<float, 2>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::WendlandC4<float, 3>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::WendlandC4<double, 2>);
BENCHMARK_TEMPLATE(BM_KernelValue, sph::WendlandC4<double, 3>);

BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::CubicSpline<float, 2>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::CubicSpline<float, 3>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::CubicSpline<double, 2>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::CubicSpline<double, 3>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::WendlandC2<float, 2>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::WendlandC2<float, 3>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::WendlandC2<double, 2>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::WendlandC2<double, 3>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::WendlandC4<float, 2>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::WendlandC4<float, 3>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::WendlandC4<double, 2>);
BENCHMARK_TEMPLATE(BM_KernelValueAndGradFactor, sph::WendlandC4<double, 3>);

BENCHMARK_MAIN();
