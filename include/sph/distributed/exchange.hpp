#pragma once
/// \file
/// Moving particles between ranks under a CurveDecomposition: migration (each particle to the
/// rank that owns its cell) and the halo (copies of a rank's particles for every rank whose
/// stencil reaches their cell). Records are any trivially copyable type; cell_of(record) gives
/// its cell's linear index in the decomposition's grid. The order of what arrives is fixed (by
/// sender, then in the order sent), so that the result does not depend on timing.
#include <cstddef>
#include <span>
#include <sph/distributed/decomposition.hpp>
#include <sph/distributed/mpi.hpp>
#include <vector>

namespace sph::distributed {

/// How many records and bytes one exchange sent from this rank to others (itself not counted).
struct ExchangeVolume {
  std::size_t records = 0;  ///< records sent
  std::size_t bytes = 0;    ///< their bytes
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

inline ExchangeVolume volume_sent(std::span<const std::size_t> offsets, int self,
                                  std::size_t record_bytes) {
  const std::size_t kept = offsets[std::size_t(self) + 1] - offsets[std::size_t(self)];
  const std::size_t records = offsets.back() - kept;
  return {records, records * record_bytes};
}
}  // namespace detail

/// Sends every record to the rank that owns its cell and returns the records this rank owns
/// now (its own that stay, and those that arrived, by sender). Collective. The total number of
/// records over all ranks is unchanged; volume, if given, receives what left this rank.
template <class T, std::floating_point S, int D, class CellOf>
std::vector<T> migrate(const Communicator& comm, const CurveDecomposition<S, D>& decomposition,
                       std::span<const T> records, CellOf&& cell_of,
                       ExchangeVolume* volume = nullptr) {
  require(decomposition.ranks() == comm.size(), "decomposition ranks", decomposition.ranks(),
          "must be the communicator's size, " + std::to_string(comm.size()));
  std::vector<std::size_t> offsets;
  const auto grouped = detail::group_by_destination<T>(
      records, comm.size(), [&](const T& r, auto&& emit) { emit(decomposition.owner(cell_of(r))); },
      offsets);
  if (volume) *volume = detail::volume_sent(offsets, comm.rank(), sizeof(T));
  return comm.exchange<T>(grouped, offsets);
}

/// CurveDecomposition::halo_destinations of every cell: the table exchange_halo sends by (a
/// solver keeps it from one re-balance to the next).
template <std::floating_point S, int D>
std::vector<std::vector<int>> halo_destination_table(
    const CurveDecomposition<S, D>& decomposition) {
  std::vector<std::vector<int>> table(decomposition.grid().cell_count());
  for (std::size_t c = 0; c < table.size(); ++c) table[c] = decomposition.halo_destinations(c);
  return table;
}

/// Sends a copy of each owned record to every other rank whose halo holds its cell
/// (destinations[cell], from halo_destination_table) and returns the copies this rank
/// receives: every particle of the cells of its halo, by sender. Collective.
template <class T, class CellOf>
std::vector<T> exchange_halo(const Communicator& comm,
                             const std::vector<std::vector<int>>& destinations,
                             std::span<const T> owned, CellOf&& cell_of,
                             ExchangeVolume* volume = nullptr) {
  auto to = [&](const T& r, auto&& emit) {
    for (const int q : destinations[cell_of(r)]) emit(q);
  };
  std::vector<std::size_t> offsets;
  const auto grouped = detail::group_by_destination<T>(owned, comm.size(), to, offsets);
  if (volume) *volume = detail::volume_sent(offsets, comm.rank(), sizeof(T));
  return comm.exchange<T>(grouped, offsets);
}

/// exchange_halo under a decomposition (its destination table built for this call).
template <class T, std::floating_point S, int D, class CellOf>
std::vector<T> exchange_halo(const Communicator& comm,
                             const CurveDecomposition<S, D>& decomposition,
                             std::span<const T> owned, CellOf&& cell_of,
                             ExchangeVolume* volume = nullptr) {
  require(decomposition.ranks() == comm.size(), "decomposition ranks", decomposition.ranks(),
          "must be the communicator's size, " + std::to_string(comm.size()));
  return exchange_halo<T>(comm, halo_destination_table(decomposition), owned, cell_of, volume);
}

}  // namespace sph::distributed
