#pragma once
/// \file
/// One rank's share of a solver run over MPI: the solver's PartitionT for a distributed run,
///
///   using Sol = sph::Solver<S, D, ..., Transport, Shifting, sph::distributed::MpiPartition<S, D>>;
///   Sol solver(components, params, whole_scene, sph::distributed::MpiPartition<S, D>(comm));
///
/// Each rank owns the particles of its cells of a CurveDecomposition (decomposition.hpp) and
/// holds copies of the others' particles in the 3^D stencil of its cells (the halo); the pair
/// loops run over its own cells only. What makes the results those of one process, bit for bit:
/// - the same candidates in the same order: a rank's particles are sorted by cell exactly as
///   one process sorts the whole set, because each particle carries its place in the previous
///   sort (cell and position in the cell), and the stable cell sort of a subset ordered that way
///   is the whole set's order restricted to the subset;
/// - halo copies set to their owners' state before each rate evaluation, after the SPS stress,
///   after each step and after the density filter (refresh_halo);
/// - the time step's limits reduced exactly (maxima) over all ranks, and one verdict of the
///   stability monitor for all (agree).
/// Not yet distributed (refused at construction or compile time): integrators that keep a
/// history between steps (Verlet), mDBC's ghost nodes, particle shifting, the removal of
/// particles (MonitorSettings::max_excluded), checkpoints, and re-balancing during the run.
/// Every rank is given the whole scene and keeps its share.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <sph/core/error.hpp>
#include <sph/distributed/decomposition.hpp>
#include <sph/distributed/exchange.hpp>
#include <sph/distributed/mpi.hpp>
#include <sph/integrator/predictor_corrector.hpp>
#include <sph/integrator/symplectic.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/fluid_pass.hpp>
#include <sph/solver/monitor.hpp>
#include <sph/solver/parameters.hpp>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

namespace sph::distributed {

namespace detail {
/// Integrators whose per-particle state lives within one step (nothing to migrate).
template <class I>
inline constexpr bool steps_without_history = false;
template <std::floating_point S, int D>
inline constexpr bool steps_without_history<Symplectic<S, D>> = true;
template <std::floating_point S, int D>
inline constexpr bool steps_without_history<PredictorCorrector<S, D>> = true;
}  // namespace detail

/// A rank's share of a distributed solver run (see the file's comment).
template <std::floating_point S, int D>
class MpiPartition {
 public:
  static constexpr bool distributed = true;  ///< the solver calls the hooks below

  /// The share of this rank of comm (every rank of comm constructs its solver with the same
  /// scene and parameters).
  explicit MpiPartition(const Communicator& comm) : comm_(comm) {}

  /// The communicator.
  const Communicator& communicator() const { return comm_; }
  /// The decomposition of the grid into the ranks' cells.
  const CurveDecomposition<S, D>& decomposition() const { return *dec_; }
  /// True when local particle i (boundary or fluid) is this rank's own; false for a halo copy.
  bool owned(std::size_t i) const { return owned_[i] != 0; }
  /// Particles of the whole run, boundary and fluid.
  std::size_t global_count() const { return global_count_; }
  /// What the last redistribution sent to other ranks: migrating particles, then the halo.
  const ExchangeVolume& last_migration() const { return migration_; }
  const ExchangeVolume& last_halo() const { return halo_; }  ///< see last_migration()

  // ---- the calls the solver makes (Solver with PartitionT = MpiPartition) ----

  /// Refuses, by name, what the distributed run cannot do yet.
  template <class Sol>
  void require_supported(const SolverParameters<S, D>& p) const {
    static_assert(detail::steps_without_history<std::remove_cvref_t<
                      decltype(std::declval<const typename Sol::ComponentsType&>().integrator)>>,
                  "a distributed solver needs an integrator without history between steps "
                  "(Symplectic, PredictorCorrector): Verlet's history does not migrate yet");
    static_assert(!Sol::uses_ghost_nodes,
                  "a distributed solver does not interpolate mDBC's ghost nodes yet");
    static_assert(!Sol::uses_shifting, "a distributed solver does not shift particles yet");
    require(p.monitor.max_excluded == 0, "monitor.max_excluded", p.monitor.max_excluded,
            "must be 0 in a distributed run (removing particles is not distributed yet)");
  }

  /// The decomposition of whole's cells (the same on every rank: whole is) and this rank's
  /// share of whole: its own particles and its halo, in construction order.
  InitialParticles<S, D> select(const InitialParticles<S, D>& whole, const CellGrid<S, D>& grid) {
    const std::size_t nb = whole.boundary.size(), nf = whole.fluid.size();
    global_count_ = nb + nf;
    auto cell_of = [&](const Vec<S, D>& x) {
      return grid.linear(grid.coords([&](int d) { return x[d]; }));
    };
    std::vector<std::uint32_t> fluid(grid.cell_count(), 0), boundary(grid.cell_count(), 0);
    for (const auto& x : whole.boundary) ++boundary[cell_of(x)];
    for (const auto& x : whole.fluid) ++fluid[cell_of(x)];
    dec_.emplace(grid, pair_loop_work(grid, fluid, boundary), comm_.size());
    destinations_.assign(grid.cell_count(), {});
    for (std::size_t c = 0; c < grid.cell_count(); ++c)
      destinations_[c] = dec_->halo_destinations(c);
    std::vector<char> present(grid.cell_count(), 0);
    for (const auto c : dec_->cells_of(comm_.rank())) present[c] = 1;
    for (const auto c : dec_->halo_cells(comm_.rank())) present[c] = 1;

    InitialParticles<S, D> mine;
    ids_.clear();
    for (std::size_t k = 0; k < nb; ++k) {
      if (!present[cell_of(whole.boundary[k])]) continue;
      mine.boundary.push_back(whole.boundary[k]);
      if (!whole.boundary_density.empty())
        mine.boundary_density.push_back(whole.boundary_density[k]);
      if (!whole.boundary_ghost_offset.empty()) {
        mine.boundary_ghost_offset.push_back(whole.boundary_ghost_offset[k]);
      }
      ids_.push_back(std::uint32_t(k));
    }
    for (std::size_t k = 0; k < nf; ++k) {
      if (!present[cell_of(whole.fluid[k])]) continue;
      mine.fluid.push_back(whole.fluid[k]);
      if (!whole.fluid_velocity.empty()) mine.fluid_velocity.push_back(whole.fluid_velocity[k]);
      if (!whole.fluid_density.empty()) mine.fluid_density.push_back(whole.fluid_density[k]);
      ids_.push_back(std::uint32_t(nb + k));
    }
    require(!mine.fluid.empty(), "fluid particles of rank " + std::to_string(comm_.rank()),
            mine.fluid.size(),
            "must be > 0: every rank needs fluid within reach (run on fewer ranks)");
    return mine;
  }

  /// Gives the particles of the share their ids in the whole scene (the construction index in
  /// whole, as one process numbers them).
  template <class Store>
  void assign_ids(Store& s) const {
    for (std::size_t i = 0; i < s.size(); ++i) s.id[i] = ids_[i];
  }

  /// At the start of a step, before the cell sort: sends the fluid particles this rank owned
  /// that left its cells to their new owners and rebuilds the halo, so that the local fluid is
  /// this rank's own and the copies of every fluid particle in its halo cells, in the order of
  /// the last sort. The first call (at construction) has nothing to do.
  template <class Store>
  void redistribute(Store& s, const CellGrid<S, D>& grid) {
    if (!sorted_) return;
    std::vector<Moving> own;
    for (std::size_t k = 0; k < s.nf; ++k) {
      const std::size_t i = s.nb + k;
      if (!owned_[i]) continue;
      Moving m{};
      m.id = s.id[i];
      m.key = key_[k];
      for (int d = 0; d < D; ++d) {
        m.x[d] = s.x[std::size_t(d)][i];
        m.v[d] = s.v[std::size_t(d)][i];
      }
      m.rho = s.rho[i];
      own.push_back(m);
    }
    auto cell = [&](const Moving& m) {
      return grid.linear(grid.coords([&](int d) { return m.x[d]; }));
    };
    auto arrived = migrate<Moving>(comm_, *dec_, own, cell, &migration_);
    const auto halo = exchange_halo<Moving>(comm_, *dec_, arrived, cell, &halo_);
    arrived.insert(arrived.end(), halo.begin(), halo.end());
    std::sort(arrived.begin(), arrived.end(),
              [](const Moving& a, const Moving& b) { return a.key < b.key; });
    const std::size_t n = s.nb + arrived.size();
    resize(s, n);
    for (std::size_t k = 0; k < arrived.size(); ++k) {
      const std::size_t i = s.nb + k;
      const Moving& m = arrived[k];
      for (int d = 0; d < D; ++d) {
        s.x[std::size_t(d)][i] = m.x[d];
        s.v[std::size_t(d)][i] = m.v[d];
      }
      s.rho[i] = m.rho;
      s.id[i] = m.id;
    }
    s.nf = arrived.size();
    s.ng = 0;
  }

  /// After the cell sort: marks the own particles, gives each own fluid particle its place in
  /// this sort (the key the next redistribution orders by), keeps only the own cells in the
  /// lists the pair loops run over, and builds the plan of refresh_halo.
  template <class Store>
  void after_sort(Store& s, const CellGrid<S, D>& grid) {
    const int me = comm_.rank();
    owned_.assign(s.nb + s.nf, 0);
    key_.assign(s.nf, 0);
    auto own_cells = [&](std::vector<std::size_t>& cells, const auto& bins, std::size_t offset,
                         bool fluid) {
      std::vector<std::size_t> kept;
      for (const std::size_t c : cells) {
        if (dec_->owner(c) != me) continue;
        kept.push_back(c);
        for (std::size_t k = bins.begin(c); k < bins.end(c); ++k) {
          owned_[offset + k] = 1;
          if (fluid) key_[k] = (std::uint64_t(c) << 32) | std::uint64_t(k - bins.begin(c));
        }
      }
      cells = std::move(kept);
    };
    own_cells(s.boundary_cells, s.boundary_bins, 0, false);
    own_cells(s.fluid_cells, s.fluid_bins, s.nb, true);
    sorted_ = true;
    build_refresh_plan(s, grid);
  }

  /// Sets every halo copy's position, velocity and density to its owner's.
  template <class Store>
  void refresh_halo(Store& s) const {
    refresh<State>(
        s,
        [&](std::size_t i) {
          State t{};
          for (int d = 0; d < D; ++d) {
            t.x[d] = s.x[std::size_t(d)][i];
            t.v[d] = s.v[std::size_t(d)][i];
          }
          t.rho = s.rho[i];
          return t;
        },
        [&](std::size_t i, const State& t) {
          for (int d = 0; d < D; ++d) {
            s.x[std::size_t(d)][i] = t.x[d];
            s.v[std::size_t(d)][i] = t.v[d];
          }
          s.rho[i] = t.rho;
        });
  }

  /// Sets every halo copy's SPS stress to its owner's (after the SPS pass, before momentum).
  template <class Store>
  void refresh_halo_stress(Store& s) const {
    using Tau = Stress<Store::tau_size>;
    refresh<Tau>(
        s,
        [&](std::size_t i) {
          Tau t{};
          for (int q = 0; q < Store::tau_size; ++q) t.tau[q] = s.tau[std::size_t(q)][i];
          return t;
        },
        [&](std::size_t i, const Tau& t) {
          for (int q = 0; q < Store::tau_size; ++q) s.tau[std::size_t(q)][i] = t.tau[q];
        });
  }

  /// The maxima the time step is computed from, over every rank (exact), and the pair count
  /// summed; the smallest pair distance stays this rank's, for its own monitor check.
  void reduce_limits(sph::detail::FluidPassResult<S>& r, S& c_max) const {
    r.amax2 = comm_.max(r.amax2);
    r.mu_max = comm_.max(r.mu_max);
    r.vmax2 = comm_.max(r.vmax2);
    c_max = comm_.max(c_max);
    r.pairs = comm_.sum(r.pairs);
  }

  /// One verdict for all ranks: the diagnosis of the lowest rank whose monitor fired, or none.
  std::optional<Diagnosis> agree(std::optional<Diagnosis> mine) const {
    const int first = comm_.min(mine ? comm_.rank() : comm_.size());
    if (first == comm_.size()) return std::nullopt;
    Diagnosis out = mine.value_or(Diagnosis{});
    struct Fixed {
      double time, value;
      long step;
      int check;
      std::uint32_t particle, quantity_length;
    } fixed{out.time,       out.value,    out.step,
            int(out.check), out.particle, std::uint32_t(out.quantity.size())};
    sph::distributed::detail::check_mpi(
        MPI_Bcast(&fixed, int(sizeof(Fixed)), MPI_BYTE, first, comm_.get()), "MPI_Bcast");
    out.quantity.resize(fixed.quantity_length);
    sph::distributed::detail::check_mpi(
        MPI_Bcast(out.quantity.data(), int(fixed.quantity_length), MPI_CHAR, first, comm_.get()),
        "MPI_Bcast");
    out.time = fixed.time;
    out.value = fixed.value;
    out.step = fixed.step;
    out.check = FailureCheck(fixed.check);
    out.particle = fixed.particle;
    return out;
  }

 private:
  /// A fluid particle on the move: what a step needs of it and its place in the last sort.
  struct Moving {
    std::uint64_t key;
    std::uint32_t id;
    S x[D], v[D], rho;
  };
  /// What refresh_halo sends of each particle.
  struct State {
    S x[D], v[D], rho;
  };
  template <int N>
  struct Stress {
    S tau[N];
  };

  template <class Store>
  static void resize(Store& s, std::size_t n) {
    for (int d = 0; d < D; ++d) {
      s.x[std::size_t(d)].resize(n);
      s.v[std::size_t(d)].resize(n);
      s.a[std::size_t(d)].resize(n);
      if constexpr (Store::has_xsph) s.drift[std::size_t(d)].resize(n);
    }
    s.rho.resize(n);
    s.pr.resize(n);
    s.drho.resize(n);
    s.id.resize(n);
    if constexpr (Store::has_sps) {
      for (auto& c : s.tau) c.resize(n);
    }
  }

  /// The plan: for each other rank, the local indices of the own particles its halo holds (by
  /// cell, boundary then fluid), and where each copy it sends lands here.
  template <class Store>
  void build_refresh_plan(const Store& s, const CellGrid<S, D>&) {
    const int ranks = comm_.size();
    std::vector<std::vector<std::uint32_t>> to(static_cast<std::size_t>(ranks));
    auto add = [&](const std::vector<std::size_t>& cells, const auto& bins, std::size_t offset) {
      for (const std::size_t c : cells) {
        for (const int q : destinations_[c]) {
          for (std::size_t k = bins.begin(c); k < bins.end(c); ++k) {
            to[std::size_t(q)].push_back(std::uint32_t(offset + k));
          }
        }
      }
    };
    add(s.boundary_cells, s.boundary_bins, 0);
    add(s.fluid_cells, s.fluid_bins, s.nb);
    send_index_.clear();
    send_offsets_.assign(std::size_t(ranks) + 1, 0);
    std::vector<std::uint32_t> ids;
    for (int q = 0; q < ranks; ++q) {
      for (const auto i : to[std::size_t(q)]) {
        send_index_.push_back(i);
        ids.push_back(s.id[i]);
      }
      send_offsets_[std::size_t(q) + 1] = send_index_.size();
    }
    const auto arrived = comm_.exchange<std::uint32_t>(ids, send_offsets_);
    // where each id is here
    local_of_id_.assign(global_count_, UINT32_MAX);
    for (std::size_t i = 0; i < s.nb + s.nf; ++i) local_of_id_[s.id[i]] = std::uint32_t(i);
    recv_index_.resize(arrived.size());
    for (std::size_t k = 0; k < arrived.size(); ++k) {
      const std::uint32_t i = local_of_id_[arrived[k]];
      require(i != UINT32_MAX && !owned_[i], "halo particle id", arrived[k],
              "must be a halo copy on rank " + std::to_string(comm_.rank()) +
                  " (the ranks disagree on the halo)");
      recv_index_[k] = i;
    }
  }

  template <class T, class Pack, class Unpack>
  void refresh(const auto&, Pack&& pack, Unpack&& unpack) const {
    std::vector<T> out(send_index_.size());
    for (std::size_t k = 0; k < send_index_.size(); ++k) out[k] = pack(send_index_[k]);
    const auto in = comm_.exchange<T>(out, send_offsets_);
    for (std::size_t k = 0; k < in.size(); ++k) unpack(recv_index_[k], in[k]);
  }

  Communicator comm_;
  std::optional<CurveDecomposition<S, D>> dec_;
  std::vector<std::vector<int>> destinations_;  ///< the ranks whose halo holds each cell
  std::vector<std::uint32_t> ids_;              ///< construction ids of the share
  std::size_t global_count_ = 0;
  bool sorted_ = false;
  std::vector<char> owned_;                ///< per local particle: 1 for own, 0 for a halo copy
  std::vector<std::uint64_t> key_;         ///< per local fluid particle: its place in the last sort
  std::vector<std::uint32_t> send_index_;  ///< own particles to send, grouped by rank
  std::vector<std::size_t> send_offsets_;  ///< ranks + 1 offsets into send_index_
  std::vector<std::uint32_t> recv_index_;  ///< where each received copy goes
  std::vector<std::uint32_t> local_of_id_;
  ExchangeVolume migration_, halo_;
};

}  // namespace sph::distributed
