#pragma once
/// \file
/// The stability monitor's part of a Solver (solver.hpp declares and documents the members):
/// what each rate evaluation records for the time step and the closest approach, and the check
/// after each step, with the removals it allows (in a distributed run agreed by every rank,
/// distributed/verdict.hpp).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <sph/solver/monitor.hpp>
#include <sph/solver/solver.hpp>
#include <sph/solver/stability_check.hpp>

namespace sph {

/// \cond IMPLEMENTATION
// (Doxygen documents these members where solver.hpp declares them.)
template <std::floating_point S, int D, KernelFor<S, D> KernelT, EquationOfState EosT,
          ViscosityFor<D> ViscosityT, DensityTreatmentFor<D> DensityT,
          IntegratorFor<S, D> IntegratorT, BoundaryFor<D> BoundaryT, TransportCorrection TransportT,
          ParticleShifting<D> ShiftingT, TensileTreatment TensileT, class PartitionT>
requires(D == 2 || D == 3) void Solver<S, D, KernelT, EosT, ViscosityT, DensityT, IntegratorT,
                                       BoundaryT, TransportT, ShiftingT, TensileT,
                                       PartitionT>::record(const detail::FluidPassResult<S>& r,
                                                           S closest_r2) {
  limits_.record(r, p_.h, c_.eos.sound_speed(p_.rho0), skin_);
  closest_r2_ = r.r2_min;
  closest_particle_ = r.closest;
  const double closest_fraction = std::sqrt(double(closest_r2)) / double(p_.dx);
  if (closest_fraction < counters_.closest_approach) {
    counters_.closest_approach = closest_fraction;
    counters_.closest_approach_time = time_;
  }
  counters_.interactions += r.pairs;
}

template <std::floating_point S, int D, KernelFor<S, D> KernelT, EquationOfState EosT,
          ViscosityFor<D> ViscosityT, DensityTreatmentFor<D> DensityT,
          IntegratorFor<S, D> IntegratorT, BoundaryFor<D> BoundaryT, TransportCorrection TransportT,
          ParticleShifting<D> ShiftingT, TensileTreatment TensileT, class PartitionT>
requires(D == 2 ||
         D == 3) std::optional<Diagnosis> Solver<S, D, KernelT, EosT, ViscosityT, DensityT,
                                                 IntegratorT, BoundaryT, TransportT, ShiftingT,
                                                 TensileT, PartitionT>::check(S dt) {
  // distributed: every candidate is marked here, and the limits are applied over all ranks
  // (spills do not count against max_excluded)
  const auto limited =
      std::size_t(std::count_if(exclusions_.begin(), exclusions_.end(), [](const Exclusion& e) {
        return e.check != FailureCheck::spilled;
      }));
  const std::size_t allowed = std::size_t(p_.monitor.max_excluded),
                    removable = allowed > limited ? allowed - limited : 0;
  const detail::StepFacts<S> facts{time_,
                                   counters_.steps,
                                   dt,
                                   closest_r2_,
                                   closest_particle_,
                                   distributed ? std::size_t(-1) : removable,
                                   distributed ? std::size_t(-1) : fluid_now()};
  auto failure = detail::stability_check(s_, p_, facts, excluded_scratch_, marked_scratch_,
                                         [&](std::size_t i) { return part_.owned(i); });
  if (!failure && stale_lists_) {
    failure = std::move(stale_lists_);
    failure->time = time_;
    failure->step = counters_.steps;
  }
  if constexpr (distributed) {
    failure = part_.agree_on_removals(std::move(failure), excluded_scratch_, marked_scratch_, s_,
                                      p_, removable, fluid_now());
  }
  if (failure) return failure;
  // (distributed: excluded holds every rank's removals, marked this rank's)
  if (!excluded_scratch_.empty()) {
    s_.remove_fluid(marked_scratch_);
    if constexpr (distributed) part_.after_removal(s_);
    c_.integrator.reorder(s_.full_order);
    sort_fluid();
    exclusions_.insert(exclusions_.end(), excluded_scratch_.begin(), excluded_scratch_.end());
  }
  return std::nullopt;
}
/// \endcond

}  // namespace sph
