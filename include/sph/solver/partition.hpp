#pragma once
/// \file
/// Which particles a solver computes: all of them (WholeDomain, the default), or, in a run over
/// several processes, those of its own cells beside a halo of copies from the other ranks
/// (sph::distributed::MpiPartition, include/sph/distributed/partition.hpp, which documents
/// every call the solver makes). The single-process policy does nothing: the solver compiles
/// every distributed step out of its code (if constexpr), and its outputs stay bit for bit.
#include <cstddef>

namespace sph::detail {

/// The single-process partition: every particle is the solver's own.
struct WholeDomain {
  static constexpr bool distributed = false;  ///< no halo, no exchange, no reductions
  /// Every particle is computed here.
  bool owned(std::size_t) const { return true; }
};

}  // namespace sph::detail
