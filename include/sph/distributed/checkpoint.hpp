#pragma once
/// \file
/// Checkpoints of a distributed run in the single-process layout (solver/particle_io.hpp): rank 0
/// gathers every rank's own particles and writes them in the order one process holds them
/// (boundary by cell, then construction id, as the stable boundary sort leaves them; fluid by
/// its place in the last sort), so that the file is, byte for byte, the one a single process
/// writes at the same step. It resumes on any number of ranks, or on one process: every rank of
/// the resumed run reads the whole file and keeps its share (MpiPartition::restart), as it keeps
/// its share of the scene at construction.
#include <algorithm>
#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <sph/distributed/mpi.hpp>
#include <sph/io/checkpoint.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/particle_io.hpp>
#include <string>
#include <vector>

namespace sph::distributed::detail {

/// One particle of a checkpoint on its way to rank 0, with its place in one process's order
/// and the integrator's H history values.
template <std::floating_point S, int D, int H>
struct SavedParticle {
  std::uint64_t key;    ///< boundary: cell, then id; fluid: its place in the last sort
  std::uint32_t id;     ///< construction id
  std::uint32_t fluid;  ///< 0 for a boundary particle, 1 for fluid
  S x[D], v[D], rho;
  [[no_unique_address]] std::array<S, H> history;
};

/// Particles an integrator's history holds (none without one).
template <class Integrator>
std::size_t history_size(const Integrator& integrator) {
  if constexpr (Integrator::history_values > 0) {
    return integrator.history_size();
  } else {
    return 0;
  }
}

/// The particle arrays of a whole run, as write_particles reads them from a store.
template <std::floating_point S, int D>
struct WholeParticles {
  std::size_t nb = 0, nf = 0;
  std::array<std::vector<S>, D> x, v;
  std::vector<S> rho;
  std::vector<std::uint32_t> id;
};

/// Collective: sends this rank's own particles (owned[i] != 0) to rank 0, which writes every
/// rank's as write_particles writes one process's store; the other ranks write nothing.
/// fluid_key[k]: fluid particle k's place in the last sort. When the integrator keeps a
/// per-particle history (MigratableIntegrator), rank 0 also returns a copy of it holding the
/// whole run's history in the order written, for its save_state.
template <class Store, std::floating_point S, int D, class Integrator>
std::optional<Integrator> write_whole_particles(StateWriter& w, const Communicator& comm,
                                                const Store& s, std::span<const char> owned,
                                                std::span<const std::uint64_t> fluid_key,
                                                const CellGrid<S, D>& grid,
                                                const Integrator& integrator) {
  constexpr int H = Integrator::history_values;
  const bool with_history = H > 0 && comm.max(std::uint64_t(history_size(integrator))) > 0;
  using Saved = SavedParticle<S, D, H>;
  std::vector<Saved> mine;
  auto add = [&](std::size_t i, std::uint64_t key, bool fluid) {
    Saved p{};
    p.key = key;
    p.id = s.id[i];
    p.fluid = fluid ? 1 : 0;
    for (int d = 0; d < D; ++d) {
      p.x[d] = s.x[std::size_t(d)][i];
      p.v[d] = s.v[std::size_t(d)][i];
    }
    p.rho = s.rho[i];
    if constexpr (H > 0) {
      if (with_history) integrator.history(i, p.history.data());
    }
    mine.push_back(p);
  };
  for (std::size_t i = 0; i < s.nb; ++i) {
    if (!owned[i]) continue;
    const auto cell = grid.linear(grid.coords([&](int d) { return s.x[std::size_t(d)][i]; }));
    add(i, (std::uint64_t(cell) << 32) | s.id[i], false);
  }
  for (std::size_t k = 0; k < s.nf; ++k) {
    if (owned[s.nb + k]) add(s.nb + k, fluid_key[k], true);
  }
  std::vector<std::size_t> to_rank_0(std::size_t(comm.size()) + 1, mine.size());
  to_rank_0[0] = 0;
  auto all = comm.exchange<Saved>(mine, to_rank_0);
  if (comm.rank() != 0) return std::nullopt;
  std::sort(all.begin(), all.end(), [](const Saved& a, const Saved& b) {
    return a.fluid != b.fluid ? a.fluid < b.fluid : a.key < b.key;
  });
  WholeParticles<S, D> whole;
  whole.nf = std::size_t(
      std::count_if(all.begin(), all.end(), [](const Saved& p) { return p.fluid == 1; }));
  whole.nb = all.size() - whole.nf;
  for (int d = 0; d < D; ++d) {
    for (const auto& p : all) {
      whole.x[std::size_t(d)].push_back(p.x[d]);
      whole.v[std::size_t(d)].push_back(p.v[d]);
    }
  }
  for (const auto& p : all) {
    whole.rho.push_back(p.rho);
    whole.id.push_back(p.id);
  }
  sph::detail::write_particles(w, whole);
  if constexpr (H > 0) {
    if (with_history) {
      Integrator gathered = integrator;
      gathered.resize_history(all.size());
      for (std::size_t i = 0; i < all.size(); ++i) gathered.set_history(i, all[i].history.data());
      return gathered;
    }
  }
  return std::nullopt;
}

/// Reads what write_whole_particles (or a single process's write_particles) wrote, for a run of
/// nb boundary and nf fluid particles at construction; besides what read_particle_arrays
/// refuses, a boundary id outside [0, nb), a fluid id outside [nb, nb + nf), or an id held twice
/// is refused (checkpoint_error naming the particle).
template <class Store, class Domain>
sph::detail::ParticlesRead<Store> read_whole_particles(StateReader& r, std::size_t nb,
                                                       std::size_t nf, const Domain& dom) {
  auto out = sph::detail::read_particle_arrays<Store>(r, nb, nf, dom);
  std::vector<char> seen(nb + nf, 0);
  for (std::size_t i = 0; i < out.id.size(); ++i) {
    const std::uint32_t id = out.id[i];
    const bool in_range = i < nb ? id < nb : (id >= nb && id < nb + nf);
    if (!in_range || seen[id]) {
      throw checkpoint_error("sph: checkpoint particle " + std::to_string(i) + " has id " +
                             std::to_string(id) +
                             (in_range ? ", held twice" : ", outside the run's ids") +
                             " (not the particles of this run)");
    }
    seen[id] = 1;
  }
  return out;
}

}  // namespace sph::distributed::detail
