#pragma once
/// \file
/// The loop helpers every family shares: a parallel loop, a screen and a maximum over an index
/// range, and the reordering of a per-particle array. Each gives the same result on any number
/// of threads.
#include <algorithm>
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

/// True if pred(i) holds for every i in [range.first, range.second): a parallel, vectorisable
/// screen (every i is evaluated; pred must have no side effects). The result does not depend on
/// the thread count.
template <class Pred>
bool parallel_all_of(std::pair<std::size_t, std::size_t> range, Pred&& pred) {
  const std::ptrdiff_t b = std::ptrdiff_t(range.first), e = std::ptrdiff_t(range.second);
  int failed = 0;
#pragma omp parallel for simd schedule(static) reduction(| : failed)
  for (std::ptrdiff_t i = b; i < e; ++i) failed |= pred(std::size_t(i)) ? 0 : 1;
  return failed == 0;
}

/// The largest f(i) over [range.first, range.second), and zero for an empty range or where
/// every f(i) is below zero. max is exact, so the result does not depend on the thread count.
template <class S, class F>
S parallel_max(std::pair<std::size_t, std::size_t> range, F&& f) {
  const std::ptrdiff_t b = std::ptrdiff_t(range.first), e = std::ptrdiff_t(range.second);
  S largest = 0;
#pragma omp parallel for simd schedule(static) reduction(max : largest)
  for (std::ptrdiff_t i = b; i < e; ++i) largest = std::max(largest, f(std::size_t(i)));
  return largest;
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
