#pragma once
/// \file
/// What happens at the edges of the domain: periodic axes wrap, and a symmetry plane gives the
/// fluid on its low side mirrored ghost particles, so that a symmetric scene may model half.
#include <cstddef>
#include <cstdint>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/solver/particle_store.hpp>
#include <vector>

namespace sph::detail {

/// Periodic axes wrap at the sort at the start of each step, so that between steps every
/// position agrees with the cell it is binned in (probes and filters rely on it).
template <class Store, std::floating_point S, int D>
void wrap_periodic(Store& s, const Domain<S, D>& dom) {
  for (int d = 0; d < D; ++d) {
    if (!dom.periodic[std::size_t(d)]) continue;
    const S lo = dom.lo[d], period = dom.hi[d] - dom.lo[d];
    S* xd = s.x[std::size_t(d)].data();
    for (std::size_t i = s.nb; i < s.nb + s.nf; ++i) {
      if (xd[i] < lo) xd[i] += period;
      if (xd[i] >= lo + period) xd[i] -= period;
    }
  }
}

/// A symmetry plane x[axis] = position (axis -1: none). Fluid must stay on its low side; the
/// fluid within reach of it is mirrored into ghost particles that the pair loops see as
/// fluid neighbours (Gomez-Gesteira et al. 2012 use the same mirror for free-slip walls).
template <std::floating_point S, int D>
struct SymmetryPlane {
  int axis = -1;
  S position = 0;

  bool active() const { return axis >= 0; }

  /// A fluid particle that crossed the plane is reflected back (specular reflection: what its
  /// mirror image did on the other side).
  template <class Store>
  void reflect(Store& s) const {
    if (!active()) return;
    const std::size_t ax = std::size_t(axis);
    for (std::size_t i = s.nb; i < s.nb + s.nf; ++i) {
      if (s.x[ax][i] > position) {
        s.x[ax][i] = 2 * position - s.x[ax][i];
        s.v[ax][i] = -s.v[ax][i];
      }
    }
  }

  /// Mirror images of the fluid particles within reach (R + skin) of the plane, sorted by cell
  /// into their own group [nb + nf, nb + nf + ng); rebuilt after every sort.
  template <class Store>
  void rebuild_ghosts(Store& s, const CellGrid<S, D>& grid, S reach) const {
    if (!active()) return;
    const std::size_t ax = std::size_t(axis);
    const S plane = position;
    std::vector<std::uint32_t>& sources = s.id_scratch;
    sources.clear();
    for (std::size_t k = 0; k < s.nf; ++k) {
      if (plane - s.x[ax][s.nb + k] < reach) sources.push_back(std::uint32_t(k));
    }
    s.ng = sources.size();
    const std::size_t n = s.nb + s.nf + s.ng;
    for (int d = 0; d < D; ++d) {
      s.x[std::size_t(d)].resize(n);
      s.v[std::size_t(d)].resize(n);
    }
    s.rho.resize(n);
    s.pr.resize(n);
    if constexpr (Store::has_sps) s.tau.resize(n);
    s.ghost_bins.keys.resize(s.ng);
    for (std::size_t g = 0; g < s.ng; ++g) {
      const std::size_t src = s.nb + sources[g];
      s.ghost_bins.keys[g] = std::uint32_t(grid.linear(grid.coords([&](int d) {
        const S xd = s.x[std::size_t(d)][src];
        return std::size_t(d) == ax ? 2 * plane - xd : xd;
      })));
    }
    s.ghost_bins.sort(grid.cell_count());
    s.ghost_source.resize(s.ng);
    for (std::size_t g = 0; g < s.ng; ++g) s.ghost_source[g] = sources[s.ghost_bins.order[g]];
    refresh_ghosts(s);
  }

  /// Ghosts take position, velocity and density from their sources, mirrored.
  template <class Store>
  void refresh_ghosts(Store& s) const {
    if (s.ng == 0) return;
    const std::size_t ax = std::size_t(axis);
    const S plane = position;
    const std::size_t g0 = s.nb + s.nf;
    for (std::size_t g = 0; g < s.ng; ++g) {
      const std::size_t src = s.nb + s.ghost_source[g], dst = g0 + g;
      for (std::size_t d = 0; d < std::size_t(D); ++d) {
        s.x[d][dst] = d == ax ? 2 * plane - s.x[d][src] : s.x[d][src];
        s.v[d][dst] = d == ax ? -s.v[d][src] : s.v[d][src];
      }
      s.rho[dst] = s.rho[src];
    }
  }

  /// Mirrors the SPS stress onto the ghosts: components with one index along the plane's
  /// normal change sign.
  template <class Store>
  void mirror_stress(Store& s) const {
    if (s.ng == 0) return;
    const std::size_t g0 = s.nb + s.nf;
    for (int q = 0; q < Store::tau_size; ++q) {
      const auto [r, c] = symmetric_index<D>(q);
      const S sign = (r == axis) != (c == axis) ? S(-1) : S(1);
      for (std::size_t g = 0; g < s.ng; ++g) {
        s.tau[g0 + g].c[q] = sign * s.tau[s.nb + s.ghost_source[g]].c[q];
      }
    }
  }
};

}  // namespace sph::detail
