#pragma once
/// \file
/// Moving particles between ranks under a CurveDecomposition: migration (each particle to the
/// rank that owns its cell) and the halo (copies of a rank's particles for every rank whose
/// stencil reaches their cell). Records are any trivially copyable type; cell_of(record) gives
/// its cell's linear index in the decomposition's grid. The order of what arrives is fixed (by
/// sender, then in the order sent), so that the result does not depend on timing. Under halo
/// routes, the exchanges are messages between neighbouring ranks (the peers) only.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <sph/distributed/decomposition.hpp>
#include <sph/distributed/mpi.hpp>
#include <vector>

namespace sph::distributed {

/// How many records and bytes one exchange sent from this rank to others (itself not counted).
struct ExchangeVolume {
  std::size_t records = 0;  ///< records sent
  std::size_t bytes = 0;    ///< their bytes
  std::size_t ranks = 0;    ///< other ranks exchanged with: the peers, or all for an all-to-all
};

namespace detail {
/// Groups records by destination: destinations(record, emit) calls emit(rank) for each rank
/// the record goes to. Returns the grouped records and fills offsets (size ranks + 1).
template <class T, class Destinations>
std::vector<T> group_by_destination(std::span<const T> records, int ranks,
                                    Destinations&& destinations,
                                    std::vector<std::size_t>& offsets) {
  offsets.assign(std::size_t(ranks) + 1, 0);
  for (const T& r : records) destinations(r, [&](int q) { ++offsets[std::size_t(q) + 1]; });
  for (int q = 0; q < ranks; ++q) offsets[std::size_t(q) + 1] += offsets[std::size_t(q)];
  std::vector<T> grouped(offsets[std::size_t(ranks)]);
  std::vector<std::size_t> next(offsets.begin(), offsets.end() - 1);
  for (const T& r : records) destinations(r, [&](int q) { grouped[next[std::size_t(q)]++] = r; });
  return grouped;
}

/// group_by_destination to the owner of each record's cell under decomposition.
template <class T, std::floating_point S, int D, class CellOf>
std::vector<T> group_by_owner(const Communicator& comm,
                              const CurveDecomposition<S, D>& decomposition,
                              std::span<const T> records, CellOf&& cell_of,
                              std::vector<std::size_t>& offsets) {
  require(decomposition.ranks() == comm.size(), "decomposition ranks", decomposition.ranks(),
          "must be the communicator's size, " + std::to_string(comm.size()));
  return group_by_destination<T>(
      records, comm.size(), [&](const T& r, auto&& emit) { emit(decomposition.owner(cell_of(r))); },
      offsets);
}

inline ExchangeVolume volume_sent(std::span<const std::size_t> offsets, int self,
                                  std::size_t record_bytes) {
  const std::size_t kept = offsets[std::size_t(self) + 1] - offsets[std::size_t(self)];
  const std::size_t records = offsets.back() - kept;
  return {records, records * record_bytes, offsets.size() - 2};
}
}  // namespace detail

/// Sends every record to the rank that owns its cell and returns the records this rank owns
/// now (its own that stay, and those that arrived, by sender). Collective. The total number of
/// records over all ranks is unchanged; volume, if given, receives what left this rank. An
/// all-to-all exchange: for a new decomposition, where a record may go to any rank.
template <class T, std::floating_point S, int D, class CellOf>
std::vector<T> migrate(const Communicator& comm, const CurveDecomposition<S, D>& decomposition,
                       std::span<const T> records, CellOf&& cell_of,
                       ExchangeVolume* volume = nullptr) {
  std::vector<std::size_t> offsets;
  const auto grouped = detail::group_by_owner<T>(comm, decomposition, records, cell_of, offsets);
  if (volume) *volume = detail::volume_sent(offsets, comm.rank(), sizeof(T));
  return comm.exchange<T>(grouped, offsets);
}

/// Where the halo copies of a rank's own cells go, and which ranks it exchanges with. Sized
/// by the rank's own cells, not the whole run's: 4 bytes per cell of the grid for the index,
/// and the destinations of the own cells only.
struct HaloRoutes {
  /// The ranks whose halo holds cell, one of this rank's own, in increasing order (empty for
  /// the cells of other ranks).
  std::span<const int> destinations(std::size_t cell) const {
    return std::span<const int>(to).subspan(first[cell], first[cell + 1] - first[cell]);
  }
  /// The ranks this one sends halo copies to or receives them from, in increasing order: the
  /// ranks whose halo holds its cells and the owners of its halo cells. Mutual, since every
  /// rank derives them from the same decomposition.
  std::vector<int> peers;
  std::vector<std::uint32_t> first;  ///< per cell + 1: where its destinations start in to
  std::vector<int> to;               ///< the destinations of the own cells, by cell
};

/// The halo routes of rank under decomposition (kept by a solver from one re-balance to the
/// next): CurveDecomposition::halo_destinations of each of its own cells, and its peers. Work
/// in proportion to the rank's own and halo cells, besides one pass over the index.
template <std::floating_point S, int D>
HaloRoutes halo_routes(const CurveDecomposition<S, D>& decomposition, int rank) {
  HaloRoutes routes;
  const std::size_t n = decomposition.grid().cell_count();
  std::vector<std::uint32_t> count(n + 1, 0);
  std::vector<std::vector<int>> own;
  const auto cells = decomposition.cells_of(rank);
  std::vector<int> peers;
  for (const std::uint32_t c : cells) {
    own.push_back(decomposition.halo_destinations(c));
    count[std::size_t(c) + 1] = std::uint32_t(own.back().size());
    peers.insert(peers.end(), own.back().begin(), own.back().end());
  }
  for (const std::uint32_t c : decomposition.halo_cells(rank)) {
    peers.push_back(decomposition.owner(c));
  }
  std::sort(peers.begin(), peers.end());
  peers.erase(std::unique(peers.begin(), peers.end()), peers.end());
  routes.peers = std::move(peers);
  for (std::size_t c = 0; c < n; ++c) count[c + 1] += count[c];
  routes.first = std::move(count);
  routes.to.resize(routes.first[n]);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    std::copy(own[k].begin(), own[k].end(),
              routes.to.begin() + std::ptrdiff_t(routes.first[cells[k]]));
  }
  return routes;
}

/// migrate between the peers of routes (built for decomposition): messages to and from the
/// neighbours only, when every rank's records go to itself or its peers, which is the case
/// whenever no record moved past the cells next to its rank's since the routes were built.
/// Otherwise, which one reduction tells every rank, the all-to-all migrate.
template <class T, std::floating_point S, int D, class CellOf>
std::vector<T> migrate(const Communicator& comm, const CurveDecomposition<S, D>& decomposition,
                       const HaloRoutes& routes, std::span<const T> records, CellOf&& cell_of,
                       ExchangeVolume* volume = nullptr) {
  std::vector<std::size_t> offsets;
  const auto grouped = detail::group_by_owner<T>(comm, decomposition, records, cell_of, offsets);
  int beyond_peers = 0;
  for (int q = 0, k = 0; q < comm.size(); ++q) {
    const bool peer = std::size_t(k) < routes.peers.size() && routes.peers[std::size_t(k)] == q;
    if (peer) ++k;
    if (q != comm.rank() && !peer && offsets[std::size_t(q) + 1] > offsets[std::size_t(q)]) {
      beyond_peers = 1;
    }
  }
  const bool all_to_all = comm.max(beyond_peers) == 1;
  if (volume) {
    *volume = detail::volume_sent(offsets, comm.rank(), sizeof(T));
    if (!all_to_all) volume->ranks = routes.peers.size();
  }
  if (all_to_all) return comm.exchange<T>(grouped, offsets);
  return comm.exchange<T>(grouped, offsets, routes.peers);
}

/// Sends a copy of each owned record (one in a cell of this rank's) to every other rank whose halo
/// holds its cell (routes.destinations(cell), from halo_routes) and returns the copies this rank
/// receives: every particle of the cells of its halo, by sender. Collective; messages between peers
/// only.
template <class T, class CellOf>
std::vector<T> exchange_halo(const Communicator& comm, const HaloRoutes& routes,
                             std::span<const T> owned, CellOf&& cell_of,
                             ExchangeVolume* volume = nullptr) {
  auto to = [&](const T& r, auto&& emit) {
    for (const int q : routes.destinations(cell_of(r))) emit(q);
  };
  std::vector<std::size_t> offsets;
  const auto grouped = detail::group_by_destination<T>(owned, comm.size(), to, offsets);
  if (volume) {
    *volume = detail::volume_sent(offsets, comm.rank(), sizeof(T));
    volume->ranks = routes.peers.size();
  }
  return comm.exchange<T>(grouped, offsets, routes.peers);
}

/// exchange_halo under a decomposition (its routes built for this call).
template <class T, std::floating_point S, int D, class CellOf>
std::vector<T> exchange_halo(const Communicator& comm,
                             const CurveDecomposition<S, D>& decomposition,
                             std::span<const T> owned, CellOf&& cell_of,
                             ExchangeVolume* volume = nullptr) {
  require(decomposition.ranks() == comm.size(), "decomposition ranks", decomposition.ranks(),
          "must be the communicator's size, " + std::to_string(comm.size()));
  return exchange_halo<T>(comm, halo_routes(decomposition, comm.rank()), owned, cell_of, volume);
}

}  // namespace sph::distributed
