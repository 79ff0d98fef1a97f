#pragma once
/// \file
/// The stability monitor's checks after each step (see MonitorSettings): the first failure
/// found, as a Diagnosis naming the particle, the quantity and the time, or the fluid particles
/// to remove instead while MonitorSettings::max_excluded allows it.
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
#include <sph/core/parallel.hpp>
#include <sph/solver/monitor.hpp>
#include <sph/solver/parameters.hpp>
#include <string>
#include <utility>
#include <vector>

namespace sph::detail {

/// What the checks need to know of the step just taken.
template <std::floating_point S>
struct StepFacts {
  double time;                   ///< time at the end of the step [s]
  long step;                     ///< steps taken, this one included
  S dt;                          ///< the step's dt
  S closest_r2;                  ///< smallest pair distance^2 at the last rate evaluation
  std::size_t closest_particle;  ///< the fluid particle that has it
  std::size_t removable;         ///< fluid particles this check may still remove
  std::size_t fluid_count;       ///< fluid particles of the run (the last is never removed)
};

/// True if no particle of s is one that stability_check acts on: every value finite, wall
/// densities > 0, fluid densities within the band, fluid positions inside the domain along its
/// non-periodic axes and below the spill height. A screen run in parallel and vectorised, so
/// that a step in which every particle is fine (nearly every step) skips the ordered scan; it
/// may flag particles the scan passes (fluid at or above the spill height inside the walls'
/// footprint, halo copies), never one that the scan would remove or fail on.
template <class Store, std::floating_point S, int D>
bool nothing_to_check(const Store& s, const SolverParameters<S, D>& p) {
  const S lo = p.rho0 * S(1 - p.monitor.density_band), hi = p.rho0 * S(1 + p.monitor.density_band);
  const S largest = std::numeric_limits<S>::max();
  const double spill_height = p.monitor.spill_height;
  const S* rho = s.rho.data();
  std::array<const S*, D> x, v;
  std::array<S, D> xlo, xhi;
  for (int d = 0; d < D; ++d) {
    x[std::size_t(d)] = s.x[std::size_t(d)].data();
    v[std::size_t(d)] = s.v[std::size_t(d)].data();
    // a periodic axis: only finite
    const bool periodic = p.domain.periodic[std::size_t(d)];
    xlo[std::size_t(d)] = periodic ? -largest : p.domain.lo[d];
    xhi[std::size_t(d)] = periodic ? largest : p.domain.hi[d];
  }
  const bool walls =
      parallel_all_of({0, s.nb}, [&](std::size_t i) { return rho[i] > 0 && rho[i] <= largest; });
  return walls && parallel_all_of({s.nb, s.nb + s.nf}, [&](std::size_t i) {
           bool fine = rho[i] >= lo && rho[i] <= hi && rho[i] <= largest &&
                       double(x[std::size_t(D - 1)][i]) < spill_height;
           for (std::size_t d = 0; d < std::size_t(D); ++d) {
             fine = fine && x[d][i] >= xlo[d] && x[d][i] <= xhi[d] && std::abs(v[d][i]) <= largest;
           }
           return fine;
         });
}

/// Runs the checks over the particles i of store s for which owned(i) (in a distributed run a
/// rank's own; a halo copy is its owner's business). Returns the first failure; otherwise the
/// fluid particles that failed the density band or left the domain and may be removed are in
/// marked (increasing indices) and their records in excluded.
template <class Store, std::floating_point S, int D, class Owned>
std::optional<Diagnosis> stability_check(const Store& s, const SolverParameters<S, D>& p,
                                         const StepFacts<S>& f, std::vector<Exclusion>& excluded,
                                         std::vector<std::size_t>& marked, Owned&& owned) {
  const auto& m = p.monitor;
  auto fail = [&](FailureCheck what, std::size_t i, std::string quantity, double value) {
    return located(Diagnosis{f.time, f.step, what, s.id[i], std::move(quantity), value}, s, i);
  };
  excluded.clear();
  marked.clear();
  // True if particle i may be removed for this failure (then it is marked and recorded). The
  // last fluid particle is never removed: a run with no fluid left stops with its diagnosis.
  // A spill does not count against f.removable.
  std::size_t limited = 0;
  auto exclude = [&](FailureCheck what, std::size_t i, double value) {
    const bool spill = what == FailureCheck::spilled;
    if (!spill && limited >= f.removable) return false;
    if (excluded.size() + 1 >= f.fluid_count) return false;
    excluded.push_back(Exclusion{f.time, f.step, what, s.id[i], value});
    marked.push_back(i);
    if (!spill) ++limited;
    return true;
  };
  // Outside the walls' footprint (along the first D - 1 axes) and at or above their top, with
  // a finite velocity (a non-finite one is a failure, not a spill).
  auto spilled = [&](std::size_t i) {
    if (!(double(s.x[std::size_t(D - 1)][i]) >= m.spill_height)) return false;
    for (int d = 0; d < D; ++d) {
      if (!std::isfinite(s.v[std::size_t(d)][i])) return false;
    }
    for (int d = 0; d < D - 1; ++d) {
      const double xd = double(s.x[std::size_t(d)][i]);
      if (xd < m.spill_lo[std::size_t(d)] || xd > m.spill_hi[std::size_t(d)]) return true;
    }
    return false;
  };
  const S lo = p.rho0 * S(1 - m.density_band), hi = p.rho0 * S(1 + m.density_band);
  const auto& dom = p.domain;
  const std::size_t scanned = nothing_to_check(s, p) ? 0 : s.nb + s.nf;
  for (std::size_t i = 0; i < scanned; ++i) {
    if (!owned(i)) continue;
    if (!std::isfinite(s.rho[i])) return fail(FailureCheck::non_finite, i, "density", s.rho[i]);
    bool removed = false;
    if (i < s.nb) {
      // Without a lower bound on wall densities (DynamicBoundary without clamp_suction) a
      // wall that fluid leaves can reach rho <= 0, where every term that divides by rho_b
      // is garbage.
      if (!(s.rho[i] > 0)) {
        return fail(FailureCheck::density_out_of_band, i, "boundary density", s.rho[i]);
      }
      continue;
    }
    if (spilled(i)) {
      const double height = double(s.x[std::size_t(D - 1)][i]);
      if (!exclude(FailureCheck::spilled, i, height)) {
        return fail(FailureCheck::spilled, i, "position along axis " + std::to_string(D - 1),
                    height);
      }
      continue;
    }
    for (int d = 0; d < D; ++d) {
      const S xd = s.x[std::size_t(d)][i], vd = s.v[std::size_t(d)][i];
      if (!std::isfinite(xd)) return fail(FailureCheck::non_finite, i, "position", xd);
      if (!std::isfinite(vd)) return fail(FailureCheck::non_finite, i, "velocity", vd);
      const bool periodic = dom.periodic[std::size_t(d)];
      if (!removed && !periodic && (xd < dom.lo[d] || xd > dom.hi[d])) {
        if (!exclude(FailureCheck::left_domain, i, xd)) {
          return fail(FailureCheck::left_domain, i, "position along axis " + std::to_string(d), xd);
        }
        removed = true;
      }
    }
    if (removed) continue;
    if (s.rho[i] < lo || s.rho[i] > hi) {
      if (!exclude(FailureCheck::density_out_of_band, i, s.rho[i])) {
        return fail(FailureCheck::density_out_of_band, i, "density", s.rho[i]);
      }
      continue;
    }
  }
  const S dmin = S(m.min_distance_fraction) * p.dx;
  if (s.nf > 0 && f.closest_r2 < dmin * dmin) {
    return fail(FailureCheck::particles_too_close, f.closest_particle, "distance / dx",
                std::sqrt(f.closest_r2) / p.dx);
  }
  if (double(f.dt) < m.min_time_step || !std::isfinite(f.dt)) {
    // (it names no culprit; a rank of a distributed run may hold no fluid particle to name)
    if (s.nf == 0)
      return Diagnosis{f.time, f.step, FailureCheck::time_step_collapse, 0, "dt", f.dt};
    return fail(FailureCheck::time_step_collapse, s.nb, "dt", f.dt);
  }
  return std::nullopt;
}

/// The diagnosis moved_beyond_skin of the fluid particle of s (among those for which owned(i))
/// farthest from where the last sort put it, if it is more than skin/2 from there; time and
/// step are the caller's.
template <class Store, std::floating_point S, class Owned>
std::optional<Diagnosis> beyond_skin(const Store& s, S skin, Owned&& owned) {
  constexpr int D = int(Store::Vector::RowsAtCompileTime);
  // every fluid particle within skin/2 (nearly every step): no ordered search for the farthest
  if (4 * s.largest_move2() <= skin * skin) return std::nullopt;
  S moved2 = 0;
  std::size_t farthest = s.nb;
  for (std::size_t i = s.nb; i < s.nb + s.nf; ++i) {
    if (!owned(i)) continue;
    S d2 = 0;
    for (int d = 0; d < D; ++d) {
      const S dd = s.x[std::size_t(d)][i] - s.x_sorted[std::size_t(d)][i - s.nb];
      d2 += dd * dd;
    }
    if (d2 > moved2) {
      moved2 = d2;
      farthest = i;
    }
  }
  if (4 * moved2 <= skin * skin) return std::nullopt;
  return located(Diagnosis{0, 0, FailureCheck::moved_beyond_skin, s.id[farthest],
                           "displacement since the cell lists were built / (skin / 2)",
                           double(2 * std::sqrt(moved2) / skin)},
                 s, farthest);
}

}  // namespace sph::detail
