#pragma once
/// \file
/// The loop helpers every family shares: a parallel loop over an index range and the
/// reordering of a per-particle array. Both give the same result on any number of threads.
#include <cstddef>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

namespace sph::detail {

/// Parallel loop over [range.first, range.second) (OpenMP when available).
template <class F>
void parallel_for(std::pair<std::size_t, std::size_t> range, F&& f) {
  const std::ptrdiff_t b = std::ptrdiff_t(range.first), e = std::ptrdiff_t(range.second);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t i = b; i < e; ++i) f(std::size_t(i));
}

/// Reorders a per-particle array so that new index k holds old element order[k]; entries
/// beyond order.size() are kept.
template <class T>
void apply_order(std::vector<T>& values, std::span<const std::uint32_t> order,
                 std::vector<T>& scratch) {
  if (values.size() < order.size()) return;
  scratch.resize(order.size());
  const std::ptrdiff_t n = std::ptrdiff_t(order.size());
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) scratch[std::size_t(k)] = values[order[std::size_t(k)]];
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) values[std::size_t(k)] = scratch[std::size_t(k)];
}

}  // namespace sph::detail
