#pragma once
/// \file
/// One verdict of the stability monitor for every rank of a distributed run: a run stops on all
/// ranks at the same step, with the same diagnosis, when the monitor fired on any of them; and
/// one list of the particles it removes instead (MonitorSettings::max_excluded).
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <sph/distributed/mpi.hpp>
#include <sph/solver/monitor.hpp>
#include <string>
#include <utility>
#include <vector>

namespace sph::distributed {

/// The diagnosis of the lowest rank whose monitor fired (mine: this rank's, if it fired), on
/// every rank; none if it fired nowhere. Collective.
inline std::optional<Diagnosis> agree_on_failure(const Communicator& comm,
                                                 std::optional<Diagnosis> mine) {
  const int first = comm.min(mine ? comm.rank() : comm.size());
  if (first == comm.size()) return std::nullopt;
  Diagnosis out = mine ? std::move(*mine) : Diagnosis{};
  struct Fixed {
    double time, value;
    std::array<double, 3> position, velocity;
    long step;
    int check, dimension;
    std::uint32_t particle, quantity_length;
  } fixed{out.time,      out.value,    out.position,
          out.velocity,  out.step,     int(out.check),
          out.dimension, out.particle, std::uint32_t(out.quantity.size())};
  detail::check_mpi(MPI_Bcast(&fixed, int(sizeof(Fixed)), MPI_BYTE, first, comm.get()),
                    "MPI_Bcast");
  out.quantity.resize(fixed.quantity_length);
  detail::check_mpi(
      MPI_Bcast(out.quantity.data(), int(fixed.quantity_length), MPI_CHAR, first, comm.get()),
      "MPI_Bcast");
  out.time = fixed.time;
  out.value = fixed.value;
  out.position = fixed.position;
  out.velocity = fixed.velocity;
  out.step = fixed.step;
  out.check = FailureCheck(fixed.check);
  out.dimension = fixed.dimension;
  out.particle = fixed.particle;
  return out;
}

namespace detail {

/// A rank's candidate for removal, on its way to every rank: its place in one process's order
/// (the fluid's sort place), the record, and where it is.
struct RemovalCandidate {
  std::uint64_t key;
  Exclusion record;
  int rank;
  std::uint64_t index;  ///< local index on that rank
};

/// The removals of a step decided over all ranks as one process decides them. Each rank's check
/// marked all its own candidates (excluded, marked: records and local indices; fluid_key: each
/// local fluid particle's sort place). A failure on any rank is every rank's verdict (the lowest
/// rank's). Otherwise the candidates, in one process's order, are removed while the run may
/// still remove (removable) and keeps a fluid particle (fluid: the run's now); the first beyond
/// is the verdict, diagnosed by its rank as one process diagnoses it. Without a verdict,
/// excluded receives every rank's removals, in that order. Collective.
template <class Store, class Domain>
std::optional<Diagnosis> agree_on_removals(const Communicator& comm, std::optional<Diagnosis> mine,
                                           std::vector<Exclusion>& excluded,
                                           const std::vector<std::size_t>& marked, const Store& s,
                                           std::span<const std::uint64_t> fluid_key,
                                           const Domain& domain, std::size_t removable,
                                           std::size_t fluid) {
  if (auto verdict = agree_on_failure(comm, std::move(mine))) {
    excluded.clear();
    return verdict;
  }
  std::vector<RemovalCandidate> own;
  for (std::size_t j = 0; j < marked.size(); ++j) {
    own.push_back({fluid_key[marked[j] - s.nb], excluded[j], comm.rank(), marked[j]});
  }
  excluded.clear();
  // (most steps have none: one reduction then, instead of an exchange)
  if (comm.sum(std::uint64_t(own.size())) == 0) return std::nullopt;
  // every rank's candidates to every rank
  std::vector<RemovalCandidate> sent;
  std::vector<std::size_t> offsets(std::size_t(comm.size()) + 1, 0);
  for (int q = 0; q < comm.size(); ++q) {
    sent.insert(sent.end(), own.begin(), own.end());
    offsets[std::size_t(q) + 1] = sent.size();
  }
  auto all = comm.exchange<RemovalCandidate>(sent, offsets);
  std::sort(all.begin(), all.end(),
            [](const RemovalCandidate& a, const RemovalCandidate& b) { return a.key < b.key; });
  // in that order, as stability_check decides: a spill does not count against removable, and
  // the last fluid particle stays
  const RemovalCandidate* refused = nullptr;
  std::size_t kept = 0, limited = 0;
  for (const auto& c : all) {
    const bool spill = c.record.check == FailureCheck::spilled;
    if ((!spill && limited >= removable) || kept + 1 >= fluid) {
      refused = &c;
      break;
    }
    ++kept;
    if (!spill) ++limited;
  }
  if (!refused) {
    for (const auto& c : all) excluded.push_back(c.record);
    return std::nullopt;
  }
  const RemovalCandidate& first_refused = *refused;
  std::optional<Diagnosis> verdict;
  if (first_refused.rank == comm.rank()) {
    const Exclusion& e = first_refused.record;
    constexpr int D = int(Store::Vector::RowsAtCompileTime);
    std::string quantity = "density";
    if (e.check == FailureCheck::spilled) quantity = "position along axis " + std::to_string(D - 1);
    if (e.check == FailureCheck::left_domain) {
      const std::size_t i = std::size_t(first_refused.index);
      for (int d = D - 1; d >= 0; --d) {
        const auto xd = s.x[std::size_t(d)][i];
        if (!domain.periodic[std::size_t(d)] && (xd < domain.lo[d] || xd > domain.hi[d])) {
          quantity = "position along axis " + std::to_string(d);
        }
      }
    }
    verdict =
        sph::detail::located(Diagnosis{e.time, e.step, e.check, e.particle, quantity, e.value}, s,
                             std::size_t(first_refused.index));
  }
  return agree_on_failure(comm, std::move(verdict));
}

}  // namespace detail

}  // namespace sph::distributed
