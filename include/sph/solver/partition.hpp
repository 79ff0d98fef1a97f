#pragma once
/// \file
/// Which particles a solver computes: all of them (WholeDomain, the default), or, in a run over
/// several processes, those of its own cells beside a halo of copies from the other ranks
/// (sph::distributed::MpiPartition, include/sph/distributed/partition.hpp, which documents
/// every call the solver makes). The single-process policy does nothing: the solver compiles
/// every distributed step out of its code (if constexpr), and its outputs stay bit for bit.
#include <cstddef>
#include <span>

namespace sph::detail {

/// The single-process partition: every particle is the solver's own.
struct WholeDomain {
  static constexpr bool distributed = false;  ///< no halo, no exchange, no reductions
  /// Every particle is computed here.
  bool owned(std::size_t) const { return true; }
  /// Probes: every point's neighbourhood is complete here.
  template <class Point>
  bool holds_point(const Point&) const {
    return true;
  }
  /// Probes: values sampled where holds_point, summed over the ranks (one rank: as they are).
  void sum_over_ranks(std::span<double>) const {}
  /// This process's rank, 0, of ranks() = 1: the one that writes the outputs.
  int rank() const { return 0; }
  int ranks() const { return 1; }  ///< see rank()
  /// True when flag is true on any rank: here, flag.
  bool any_rank(bool flag) const { return flag; }
  /// Waits until every rank is here: nothing to wait for.
  void synchronise() const {}
};

}  // namespace sph::detail
