#pragma once
/// \file
/// One verdict of the stability monitor for every rank of a distributed run: a run stops on all
/// ranks at the same step, with the same diagnosis, when the monitor fired on any of them.
#include <cstdint>
#include <optional>
#include <sph/distributed/mpi.hpp>
#include <sph/solver/monitor.hpp>
#include <utility>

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
    long step;
    int check;
    std::uint32_t particle, quantity_length;
  } fixed{out.time,       out.value,    out.step,
          int(out.check), out.particle, std::uint32_t(out.quantity.size())};
  detail::check_mpi(MPI_Bcast(&fixed, int(sizeof(Fixed)), MPI_BYTE, first, comm.get()),
                    "MPI_Bcast");
  out.quantity.resize(fixed.quantity_length);
  detail::check_mpi(
      MPI_Bcast(out.quantity.data(), int(fixed.quantity_length), MPI_CHAR, first, comm.get()),
      "MPI_Bcast");
  out.time = fixed.time;
  out.value = fixed.value;
  out.step = fixed.step;
  out.check = FailureCheck(fixed.check);
  out.particle = fixed.particle;
  return out;
}

}  // namespace sph::distributed
