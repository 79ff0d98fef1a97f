#pragma once
/// \file
/// How a rank takes its share of a whole particle set (MpiPartition's construction and
/// restart), and moves its boundary particles when the cells are cut again: the steps of
/// partition.hpp that rebuild a rank's particles rather than update them.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <sph/core/error.hpp>
#include <sph/distributed/decomposition.hpp>
#include <sph/distributed/exchange.hpp>
#include <sph/distributed/mpi.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/parameters.hpp>
#include <sph/solver/particle_io.hpp>
#include <string>
#include <utility>
#include <vector>

namespace sph::distributed::detail {

/// Sizes every per-particle array of a particle store for n particles.
template <class Store>
void resize_store(Store& s, std::size_t n) {
  for (std::size_t d = 0; d < s.x.size(); ++d) {
    s.x[d].resize(n);
    s.v[d].resize(n);
    s.a[d].resize(n);
    if constexpr (Store::has_xsph) s.drift[d].resize(n);
  }
  s.rho.resize(n);
  s.pr.resize(n);
  s.drho.resize(n);
  s.id.resize(n);
  if constexpr (Store::has_sps) s.tau.resize(n);
}

/// A rank's share of a whole particle set.
template <std::floating_point S, int D>
struct Share {
  CurveDecomposition<S, D> decomposition;  ///< of the whole set's cells
  InitialParticles<S, D> particles;        ///< own and halo, in the whole set's order
  std::vector<std::uint32_t> ids;          ///< the id of each, boundary first
  std::vector<std::size_t> taken;          ///< the index in the whole set of each
};

/// The decomposition of whole's cells (the same on every rank: whole is) by pair-loop work, and
/// this rank's share of whole: the particles of its cells and of their halo (widened by
/// far_reads), in whole's order. id_of(k): the id of whole's particle k (boundary first, then
/// fluid). Throws when the rank holds no fluid.
template <std::floating_point S, int D, class IdOf>
Share<S, D> take_share(const Communicator& comm, const InitialParticles<S, D>& whole, IdOf&& id_of,
                       const CellGrid<S, D>& grid, const std::vector<FarRead>& far_reads) {
  const std::size_t nb = whole.boundary.size(), nf = whole.fluid.size();
  auto cell_of = [&](const Vec<S, D>& x) {
    return grid.linear(grid.coords([&](int d) { return x[d]; }));
  };
  std::vector<std::uint32_t> fluid(grid.cell_count(), 0), boundary(grid.cell_count(), 0);
  for (const auto& x : whole.boundary) ++boundary[cell_of(x)];
  for (const auto& x : whole.fluid) ++fluid[cell_of(x)];
  Share<S, D> out{
      CurveDecomposition<S, D>(grid, pair_loop_work(grid, fluid, boundary), comm.size(), far_reads),
      {},
      {},
      {}};
  std::vector<char> present(grid.cell_count(), 0);
  for (const auto c : out.decomposition.cells_of(comm.rank())) present[c] = 1;
  for (const auto c : out.decomposition.halo_cells(comm.rank())) present[c] = 1;
  auto& mine = out.particles;
  for (std::size_t k = 0; k < nb; ++k) {
    if (!present[cell_of(whole.boundary[k])]) continue;
    mine.boundary.push_back(whole.boundary[k]);
    if (!whole.boundary_density.empty()) mine.boundary_density.push_back(whole.boundary_density[k]);
    if (!whole.boundary_ghost_offset.empty()) {
      mine.boundary_ghost_offset.push_back(whole.boundary_ghost_offset[k]);
    }
    out.ids.push_back(id_of(k));
    out.taken.push_back(k);
  }
  for (std::size_t k = 0; k < nf; ++k) {
    if (!present[cell_of(whole.fluid[k])]) continue;
    mine.fluid.push_back(whole.fluid[k]);
    if (!whole.fluid_velocity.empty()) mine.fluid_velocity.push_back(whole.fluid_velocity[k]);
    if (!whole.fluid_density.empty()) mine.fluid_density.push_back(whole.fluid_density[k]);
    out.ids.push_back(id_of(nb + k));
    out.taken.push_back(nb + k);
  }
  require(!mine.fluid.empty(), "fluid particles of rank " + std::to_string(comm.rank()),
          mine.fluid.size(),
          "must be > 0: every rank needs fluid within reach (run on fewer ranks)");
  return out;
}

/// The particles read from a checkpoint (nb boundary first), as a scene to take a share of;
/// each boundary particle gets the ghost offset of its id from ghost_offset_of_id, if that is
/// not empty (a checkpoint does not hold them: the scene's walls do not change).
template <std::floating_point S, int D, class Store>
InitialParticles<S, D> scene_from(const sph::detail::ParticlesRead<Store>& read, std::size_t nb,
                                  const std::vector<Vec<S, D>>& ghost_offset_of_id) {
  InitialParticles<S, D> whole;
  auto at = [&](const auto& c, std::size_t i) {
    Vec<S, D> out;
    for (int d = 0; d < D; ++d) out[d] = c[std::size_t(d)][i];
    return out;
  };
  for (std::size_t i = 0; i < nb; ++i) {
    whole.boundary.push_back(at(read.x, i));
    whole.boundary_density.push_back(read.rho[i]);
    if (!ghost_offset_of_id.empty()) {
      whole.boundary_ghost_offset.push_back(ghost_offset_of_id[read.id[i]]);
    }
  }
  for (std::size_t i = nb; i < nb + read.nf; ++i) {
    whole.fluid.push_back(at(read.x, i));
    whole.fluid_velocity.push_back(at(read.v, i));
    whole.fluid_density.push_back(read.rho[i]);
  }
  return whole;
}

/// Keeps of integrator's history (read from a checkpoint: the whole set's) that of the share
/// only, in the share's order: particle j gets the history of the whole set's taken[j].
template <std::floating_point S, class Integrator>
void keep_history_of_share(Integrator& integrator, const std::vector<std::size_t>& taken) {
  constexpr int H = Integrator::history_values;
  if constexpr (H > 0) {
    if (integrator.history_size() == 0) return;
    Integrator local = integrator;
    local.resize_history(taken.size());
    std::array<S, std::size_t(H)> values;
    for (std::size_t j = 0; j < taken.size(); ++j) {
      integrator.history(taken[j], values.data());
      local.set_history(j, values.data());
    }
    integrator = std::move(local);
  }
}

/// A boundary particle on the move at a re-balance, with the integrator's H history values.
template <std::floating_point S, int D, int H>
struct Wall {
  std::uint32_t id;
  S x[D], rho;
  [[no_unique_address]] std::array<S, H> history;
};

/// After the cells were cut again (dec, routes): sends this rank's own boundary particles
/// (owned[i] != 0), with their history, to their new owners and halos, and rebuilds the
/// boundary group of s as one process holds it: by cell, then construction id, which the
/// solver's stable boundary sort keeps, with the ghost offset of each id from
/// ghost_offset_of_id (if not empty). The fluid is left for the caller to rebuild (s.nf = 0).
template <class Store, std::floating_point S, int D, class Integrator>
void move_boundary(const Communicator& comm, const CurveDecomposition<S, D>& dec,
                   const HaloRoutes& routes, Store& s, const CellGrid<S, D>& grid,
                   const std::vector<char>& owned, Integrator& integrator,
                   const std::vector<Vec<S, D>>& ghost_offset_of_id) {
  constexpr int H = Integrator::history_values;
  using W = Wall<S, D, H>;
  std::vector<W> walls;
  for (std::size_t i = 0; i < s.nb; ++i) {
    if (!owned[i]) continue;
    W w{};
    w.id = s.id[i];
    for (int d = 0; d < D; ++d) w.x[d] = s.x[std::size_t(d)][i];
    w.rho = s.rho[i];
    if constexpr (H > 0) integrator.history(i, w.history.data());
    walls.push_back(w);
  }
  auto cell = [&](const W& w) { return grid.linear(grid.coords([&](int d) { return w.x[d]; })); };
  auto arrived = migrate<W>(comm, dec, walls, cell);
  const auto halo = exchange_halo<W>(comm, routes, arrived, cell);
  arrived.insert(arrived.end(), halo.begin(), halo.end());
  std::sort(arrived.begin(), arrived.end(), [&](const W& a, const W& b) {
    const auto ca = cell(a), cb = cell(b);
    return ca != cb ? ca < cb : a.id < b.id;
  });
  resize_store(s, arrived.size());
  if constexpr (H > 0) integrator.resize_history(arrived.size());
  for (std::size_t i = 0; i < arrived.size(); ++i) {
    for (int d = 0; d < D; ++d) {
      s.x[std::size_t(d)][i] = arrived[i].x[d];
      s.v[std::size_t(d)][i] = S(0);
    }
    s.rho[i] = arrived[i].rho;
    s.id[i] = arrived[i].id;
    if constexpr (H > 0) integrator.set_history(i, arrived[i].history.data());
  }
  s.nb = arrived.size();
  s.nf = 0;
  if (!ghost_offset_of_id.empty()) {
    for (int d = 0; d < D; ++d) {
      auto& c = s.ghost_offset[std::size_t(d)];
      c.resize(s.nb);
      for (std::size_t i = 0; i < s.nb; ++i) c[i] = ghost_offset_of_id[s.id[i]][d];
    }
  }
  s.sort_boundary(grid);
}

}  // namespace sph::distributed::detail
