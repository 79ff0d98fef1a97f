#pragma once
/// \file
/// The particle arrays of a checkpoint: what a solver's save_state writes of its particle store
/// and load_state reads back. Boundary and fluid only; mirror ghosts, rates, pressures and cell
/// lists are recomputed from these.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <sph/io/checkpoint.hpp>
#include <sph/solver/handed_state.hpp>
#include <string>
#include <vector>

namespace sph::detail {

/// Writes the counts, then positions, velocities, densities and ids of [0, nb + nf).
template <class Store>
void write_particles(StateWriter& w, const Store& s) {
  w.value(std::uint64_t(s.nb));
  w.value(std::uint64_t(s.nf));
  const std::size_t n = s.nb + s.nf;
  auto first_n = [n](const auto& vec) { return std::span(vec.data(), n); };
  for (std::size_t d = 0; d < s.x.size(); ++d) {
    w.values(first_n(s.x[d]));
    w.values(first_n(s.v[d]));
  }
  w.values(first_n(s.rho));
  w.values(first_n(s.id));
}

/// Particle arrays read from a checkpoint, not yet applied.
template <class Store>
struct ParticlesRead {
  std::size_t nf = 0;
  typename Store::Components x, v;
  decltype(Store::rho) rho;
  decltype(Store::id) id;

  /// Copies them into s (sized as at construction: the same boundary, at least nf fluid).
  void apply(Store& s) const {
    for (std::size_t d = 0; d < x.size(); ++d) {
      std::copy(x[d].begin(), x[d].end(), s.x[d].begin());
      std::copy(v[d].begin(), v[d].end(), s.v[d].begin());
    }
    std::copy(rho.begin(), rho.end(), s.rho.begin());
    std::copy(id.begin(), id.end(), s.id.begin());
    s.nf = nf;
  }
};

/// Reads what write_particles wrote: nb boundary and between 1 and max_nf fluid particles
/// (fewer than a run started with are left when particles were removed, never all); throws
/// checkpoint_error naming what differs, or the first particle whose position is not finite or
/// outside dom (along a periodic axis: more than a period outside), whose velocity is not finite
/// or whose density is not finite and positive (no state a stable run saves).
template <class Store, class Domain>
ParticlesRead<Store> read_particle_arrays(StateReader& r, std::size_t nb, std::size_t max_nf,
                                          const Domain& dom) {
  const auto nb_read = r.value<std::uint64_t>("boundary count");
  const auto nf = r.value<std::uint64_t>("fluid count");
  if (nb_read != nb || nf > max_nf) {
    throw checkpoint_error("sph: checkpoint has " + std::to_string(nb_read) + " boundary and " +
                           std::to_string(nf) + " fluid particles, this run " + std::to_string(nb) +
                           " and " + std::to_string(max_nf));
  }
  if (nf == 0) throw checkpoint_error("sph: checkpoint has no fluid particles (a run keeps one)");
  ParticlesRead<Store> out;
  out.nf = std::size_t(nf);
  const std::size_t n = nb + out.nf;
  for (std::size_t d = 0; d < out.x.size(); ++d) {
    r.values(out.x[d], n, "positions");
    r.values(out.v[d], n, "velocities");
  }
  r.values(out.rho, n, "densities");
  r.values(out.id, n, "particle ids");
  if (auto bad = first_invalid_state(out.x, out.v, out.rho, 0, n, dom, true)) {
    throw checkpoint_error("sph: checkpoint particle " + std::to_string(bad->index) + " has " +
                           bad->what + " (not a state a stable run saves)");
  }
  return out;
}

/// Reads what write_particles wrote, for a store s with the same boundary particles and at
/// least as many fluid particles as the checkpoint (read_particle_arrays says what is refused),
/// and whose boundary ids are s's, in s's order. s is not changed.
template <class Store, class Domain>
ParticlesRead<Store> read_particles(StateReader& r, const Store& s, const Domain& dom) {
  auto out = read_particle_arrays<Store>(r, s.nb, s.nf, dom);
  // The boundary never moves or reorders after construction: the same particles in the same
  // order, or per-boundary data kept outside the checkpoint (mDBC's ghost offsets) would
  // belong to other particles.
  for (std::size_t i = 0; i < s.nb; ++i) {
    if (out.id[i] != s.id[i]) {
      throw checkpoint_error("sph: checkpoint boundary particle " + std::to_string(i) + " has id " +
                             std::to_string(out.id[i]) + ", this run " + std::to_string(s.id[i]) +
                             " (not the same boundary particles)");
    }
  }
  return out;
}

}  // namespace sph::detail
