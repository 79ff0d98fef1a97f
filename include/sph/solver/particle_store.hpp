#pragma once
/// \file
/// The particle store: every per-particle array of a solver, structure-of-arrays, and the
/// cell sort that keeps them in cell order.
///
/// Particles are kept in three groups, boundary [0, nb), fluid [nb, nb + nf) and mirror ghosts
/// [nb + nf, nb + nf + ng); each group is ordered by cell of a uniform grid of edge >= R + skin
/// (a stable counting sort, O(N)), so that the neighbours of a particle are nine (3D)
/// contiguous runs of memory that the compiler vectorises. A composition pays only for the
/// arrays it uses: the XSPH drift velocity, the SPS stress and the shifting sums exist only
/// when composed.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <sph/core/parallel.hpp>
#include <sph/core/types.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/avx512.hpp>
#include <sph/solver/parameters.hpp>
#include <type_traits>
#include <utility>
#include <vector>

namespace sph::detail {

/// Stands in for an array a composition does not use.
struct Empty {};

/// Number of independent components of a symmetric D x D tensor.
template <int D>
inline constexpr int symmetric_size = D*(D + 1) / 2;

/// True where the fluid pass loads its neighbours' stress records whole, 16 at a time, and
/// transposes them in registers (avx512.hpp) instead of gathering each component lane by lane.
template <std::floating_point S, int D>
inline constexpr bool transposes_stress =
#if defined(SPH_AVX512)
    (std::is_same_v<S, float> && D == 3);
#else
    false;
#endif

/// The SPS stress of one particle, tau / rho^2: its independent components in symmetric_index
/// order. Where the fluid pass transposes the records (transposes_stress) they are padded to 8
/// floats and aligned to 32 bytes, so that each loads as one half of a register; elsewhere a
/// record is just its components.
template <std::floating_point S, int D>
struct alignas(transposes_stress<S, D> ? 32 : alignof(S)) StressRecord {
  static constexpr int size = transposes_stress<S, D> ? 8 : symmetric_size<D>;
  S c[size] = {};
};

/// Row and column of component k of a symmetric tensor stored as xx, yy, (zz), xy, (xz, yz).
template <int D>
constexpr std::pair<int, int> symmetric_index(int k) {
  if (k < D) return {k, k};
  if (D == 2) return {0, 1};
  constexpr std::array<std::pair<int, int>, 3> off{{{0, 1}, {0, 2}, {1, 2}}};
  return off[std::size_t(k - D)];
}

/// The particle arrays of a solver. Xsph: the drift velocity is stored; Sps: the SPS stress
/// (divided by rho^2, as the momentum equation uses it) is stored; Shift: the shifting sums of
/// the last rate evaluation are stored.
template <std::floating_point S, int D, bool Xsph, bool Sps, bool Shift>
struct ParticleStore {
  using Vector = Vec<S, D>;
  using Components = std::array<std::vector<S>, D>;
  static constexpr int tau_size = symmetric_size<D>;
  static constexpr bool has_xsph = Xsph;       ///< the drift velocity is stored
  static constexpr bool has_sps = Sps;         ///< the SPS stress is stored
  static constexpr bool has_shifting = Shift;  ///< the shifting sums are stored

  std::size_t nb = 0;  ///< boundary particles
  std::size_t nf = 0;  ///< fluid particles
  std::size_t ng = 0;  ///< mirror ghosts (after the fluid)
  Components x, v, a;
  std::vector<S> rho;
  std::vector<S> pr;  ///< p / rho^2 from the equation of state
  std::vector<S> drho;
  std::vector<std::uint32_t> id;  ///< the index each particle had at construction
  [[no_unique_address]] std::conditional_t<Xsph, Components, Empty> drift;
  [[no_unique_address]] std::conditional_t<Sps, std::vector<StressRecord<S, D>>, Empty> tau;
  /// The fluid's ShiftSums of the last rate evaluation, by fluid index (from nb): grad C along
  /// each axis, then div r. Written by every evaluation and read at the end of its step, before
  /// any sort, so they are not reordered with the particles.
  [[no_unique_address]] std::conditional_t<Shift, std::array<std::vector<S>, D + 1>, Empty>
      shift_sums;

  /// Boundary particles: the vector to each one's ghost node (InitialParticles::
  /// boundary_ghost_offset); empty unless the boundary interpolates its density.
  Components ghost_offset;
  CellBins fluid_bins, boundary_bins, ghost_bins;
  std::vector<std::uint32_t> ghost_source;  ///< fluid index (from nb) each ghost mirrors
  std::vector<std::size_t> fluid_cells, boundary_cells;  ///< the non-empty cells of a group
  /// Fluid positions at the last sort: the cell lists are valid while no particle is more
  /// than skin / 2 from here (the monitor checks it exactly).
  Components x_sorted;
  /// The order the last sort or removal applied to [0, nb + nf): new i holds old full_order[i].
  std::vector<std::uint32_t> full_order;
  std::vector<S> scratch;
  std::vector<std::uint32_t> id_scratch;

  /// Boundary and fluid particles, mirror ghosts not counted.
  std::size_t size() const { return nb + nf; }

  /// Sizes every array for init's particles and fills them, boundary first, then fluid: the
  /// given positions, velocities (0 if none) and densities (rho0 if none), ids in that order
  /// (the fluid's k-th particle has id nb + k), and with ghost_nodes each boundary particle's
  /// ghost offset. Not sorted.
  void assign(const InitialParticles<S, D>& init, S rho0, bool ghost_nodes) {
    nb = init.boundary.size();
    nf = init.fluid.size();
    const std::size_t n = nb + nf;
    for (int d = 0; d < D; ++d) {
      x[std::size_t(d)].assign(n, S(0));
      v[std::size_t(d)].assign(n, S(0));
      a[std::size_t(d)].assign(n, S(0));
      if constexpr (Xsph) drift[std::size_t(d)].assign(n, S(0));
    }
    rho.assign(n, rho0);
    pr.assign(n, S(0));
    drho.assign(n, S(0));
    id.assign(n, 0);
    if constexpr (Sps) tau.assign(n, StressRecord<S, D>{});
    auto set = [&](std::size_t i, const Vector& pos, const Vector& vel, S density) {
      for (int d = 0; d < D; ++d) {
        x[std::size_t(d)][i] = pos[d];
        v[std::size_t(d)][i] = vel[d];
      }
      rho[i] = density;
    };
    for (std::size_t k = 0; k < nb; ++k) {
      set(k, init.boundary[k], Vector::Zero(),
          init.boundary_density.empty() ? rho0 : init.boundary_density[k]);
    }
    if (ghost_nodes) {
      for (int d = 0; d < D; ++d) {
        auto& c = ghost_offset[std::size_t(d)];
        c.resize(nb);
        for (std::size_t k = 0; k < nb; ++k) c[k] = init.boundary_ghost_offset[k][d];
      }
    }
    for (std::size_t k = 0; k < nf; ++k) {
      set(nb + k, init.fluid[k],
          init.fluid_velocity.empty() ? Vector::Zero() : init.fluid_velocity[k],
          init.fluid_density.empty() ? rho0 : init.fluid_density[k]);
    }
    for (std::size_t i = 0; i < n; ++i) id[i] = std::uint32_t(i);
  }

  static Vector gather(const Components& c, std::size_t i) {
    Vector out;
    for (int d = 0; d < D; ++d) out[d] = c[std::size_t(d)][i];
    return out;
  }

  /// Sorts particles [begin, end) by cell of grid and reorders their arrays; bins holds the
  /// cell ranges relative to begin, cells the non-empty cells.
  void sort_group(const CellGrid<S, D>& grid, std::size_t begin, std::size_t end, CellBins& bins,
                  std::vector<std::size_t>& cells) {
    const std::size_t n = end - begin;
    const std::ptrdiff_t sn = std::ptrdiff_t(n);
    bins.keys.resize(n);
    // The keys and the gathers are independent per particle (parallel, same result); the
    // counting sort between them is serial, so that it stays stable.
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t k = 0; k < sn; ++k) {
      const std::size_t i = begin + std::size_t(k);
      bins.keys[std::size_t(k)] =
          std::uint32_t(grid.linear(grid.coords([&](int d) { return x[std::size_t(d)][i]; })));
    }
    bins.sort(grid.cell_count());
    auto reorder = [&](auto& vec, auto& buffer) {
      buffer.resize(n);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t k = 0; k < sn; ++k) {
        buffer[std::size_t(k)] = vec[begin + bins.order[std::size_t(k)]];
      }
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t k = 0; k < sn; ++k) vec[begin + std::size_t(k)] = buffer[std::size_t(k)];
    };
    for (int d = 0; d < D; ++d) {
      reorder(x[std::size_t(d)], scratch);
      reorder(v[std::size_t(d)], scratch);
    }
    reorder(rho, scratch);
    reorder(id, id_scratch);
    cells.clear();
    for (std::size_t c = 0; c < grid.cell_count(); ++c) {
      if (bins.begin(c) != bins.end(c)) cells.push_back(c);
    }
  }

  /// Sorts the boundary by cell; the ghost offsets, if any, follow.
  void sort_boundary(const CellGrid<S, D>& grid) {
    sort_group(grid, 0, nb, boundary_bins, boundary_cells);
    for (auto& c : ghost_offset) apply_order(c, boundary_bins.order, scratch);
  }

  /// The largest squared distance of a fluid particle from where the last sort put it (in
  /// parallel), +inf where a displacement is not finite.
  S largest_move2() const {
    // (one pointer per axis, not an array of them: GCC turned the loads through an array of
    // pointers into hardware gathers instead of contiguous loads)
    const S* const x0 = x[0].data() + nb;
    const S* const x1 = x[1].data() + nb;
    const S* const x2 = x[D - 1].data() + nb;
    const S* const sorted0 = x_sorted[0].data();
    const S* const sorted1 = x_sorted[1].data();
    const S* const sorted2 = x_sorted[D - 1].data();
    return parallel_max<S>({0, nf}, [=](std::size_t k) {
      S d2 = 0;
      const S d0 = x0[k] - sorted0[k], d1 = x1[k] - sorted1[k];
      d2 += d0 * d0;
      d2 += d1 * d1;
      if constexpr (D == 3) {
        const S dz = x2[k] - sorted2[k];
        d2 += dz * dz;
      }
      return d2 <= std::numeric_limits<S>::max() ? d2 : std::numeric_limits<S>::infinity();
    });
  }

  /// Sorts the fluid by cell, keeps the sorted positions and sets full_order to the order
  /// applied, which per-particle state kept elsewhere (the integrator's) must follow.
  void sort_fluid(const CellGrid<S, D>& grid) {
    sort_group(grid, nb, nb + nf, fluid_bins, fluid_cells);
    for (int d = 0; d < D; ++d) {
      auto& kept = x_sorted[std::size_t(d)];
      const auto& xd = x[std::size_t(d)];
      kept.resize(nf);
#pragma omp parallel for schedule(static)
      for (std::ptrdiff_t k = 0; k < std::ptrdiff_t(nf); ++k) {
        kept[std::size_t(k)] = xd[nb + std::size_t(k)];
      }
    }
    full_order.resize(nb + nf);
    for (std::size_t i = 0; i < nb; ++i) full_order[i] = std::uint32_t(i);
    for (std::size_t k = 0; k < nf; ++k)
      full_order[nb + k] = std::uint32_t(nb + fluid_bins.order[k]);
  }

  /// Removes the fluid particles at the given (increasing) indices; the others keep their
  /// order, and full_order says which old particle each new index holds. The caller re-sorts.
  void remove_fluid(const std::vector<std::size_t>& marked) {
    full_order.clear();
    for (std::size_t i = 0; i < nb; ++i) full_order.push_back(std::uint32_t(i));
    std::size_t next = 0;
    for (std::size_t i = nb; i < nb + nf; ++i) {
      if (next < marked.size() && marked[next] == i) {
        ++next;
      } else {
        full_order.push_back(std::uint32_t(i));
      }
    }
    for (int d = 0; d < D; ++d) {
      apply_order(x[std::size_t(d)], full_order, scratch);
      apply_order(v[std::size_t(d)], full_order, scratch);
    }
    apply_order(rho, full_order, scratch);
    apply_order(id, full_order, id_scratch);
    nf -= marked.size();
  }

  /// Bytes held by every array, the cell arrays included.
  std::size_t bytes() const {
    std::size_t total = 0;
    auto add = [&](const auto& vec) { total += vec.capacity() * sizeof(vec[0]); };
    for (const auto& c : x) add(c);
    for (const auto& c : v) add(c);
    for (const auto& c : a) add(c);
    for (const auto& c : x_sorted) add(c);
    for (const auto& c : ghost_offset) add(c);
    add(rho);
    add(pr);
    add(drho);
    add(id);
    add(scratch);
    add(id_scratch);
    add(full_order);
    if constexpr (Xsph) {
      for (const auto& c : drift) add(c);
    }
    if constexpr (Sps) add(tau);
    if constexpr (Shift) {
      for (const auto& c : shift_sums) add(c);
    }
    add(ghost_source);
    for (const auto* bins : {&fluid_bins, &boundary_bins, &ghost_bins}) {
      add(bins->keys);
      add(bins->order);
      add(bins->starts);
    }
    add(fluid_cells);
    add(boundary_cells);
    return total;
  }
};

}  // namespace sph::detail
