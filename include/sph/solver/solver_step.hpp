#pragma once
/// \file
/// How a Solver takes a step (solver.hpp declares and documents the members): the rate
/// evaluation with its passes in order, the step with its shift and the neighbour-list rebuilds
/// it may need, the periodic density filter, and the cell sort every one of these relies on.
#include <chrono>
#include <optional>
#include <sph/core/thread_governor.hpp>
#include <sph/solver/boundary_pass.hpp>
#include <sph/solver/filter_pass.hpp>
#include <sph/solver/fluid_pass.hpp>
#include <sph/solver/ghost_node_pass.hpp>
#include <sph/solver/handed_state.hpp>
#include <sph/solver/shifting_pass.hpp>
#include <sph/solver/solver.hpp>
#include <sph/solver/sps_pass.hpp>
#include <sph/solver/stability_check.hpp>

namespace sph {

/// \cond IMPLEMENTATION
// (Doxygen documents these members where solver.hpp declares them.)
template <std::floating_point S, int D, KernelFor<S, D> KernelT, EquationOfState EosT,
          ViscosityFor<D> ViscosityT, DensityTreatmentFor<D> DensityT,
          IntegratorFor<S, D> IntegratorT, BoundaryFor<D> BoundaryT, TransportCorrection TransportT,
          ParticleShifting<D> ShiftingT, TensileTreatment TensileT, class PartitionT>
requires(D == 2 ||
         D == 3) void Solver<S, D, KernelT, EosT, ViscosityT, DensityT, IntegratorT, BoundaryT,
                             TransportT, ShiftingT, TensileT, PartitionT>::evaluate_rates() {
  ++counters_.evaluations;
  // Within a step, an evaluation after the first sees positions the lists were not built
  // for: the monitor stops the run if one is beyond skin/2 (not seen in practice: the time
  // step keeps the half-step drift within 0.225 skin, section 2.9 of solver.md).
  if (evaluations_in_step_++ > 0 && !stale_lists_) {
    stale_lists_ = detail::beyond_skin(s_, skin_, [&](std::size_t i) { return part_.owned(i); });
  }
  if constexpr (distributed) part_.refresh_halo(s_);
  bound_boundary_density();
  plane_.refresh_ghosts(s_);
  if constexpr (uses_ghost_nodes) {
    detail::ghost_node_pass(c_, s_, grid_, radius_, mass_,
                            [&](std::size_t b) { return part_.owned(b); });
    if constexpr (distributed) part_.refresh_halo_density(s_);
  }
  update_pressure_terms();
  if constexpr (uses_sps) {
    detail::sps_pass(c_, s_, grid_, radius_, mass_);
    if constexpr (distributed) part_.refresh_halo_stress(s_);
    plane_.mirror_stress(s_);
  }
  auto found = detail::fluid_pass(c_, s_, grid_, radius_, mass_, p_.h, p_.gravity);
  S closest_r2 = found.r2_min;
  if constexpr (distributed) closest_r2 = part_.reduce_limits(found, limits_.c_max);
  record(found, closest_r2);
  if constexpr (BoundaryT::evolves_density) detail::boundary_pass(c_, s_, grid_, radius_, mass_);
}

template <std::floating_point S, int D, KernelFor<S, D> KernelT, EquationOfState EosT,
          ViscosityFor<D> ViscosityT, DensityTreatmentFor<D> DensityT,
          IntegratorFor<S, D> IntegratorT, BoundaryFor<D> BoundaryT, TransportCorrection TransportT,
          ParticleShifting<D> ShiftingT, TensileTreatment TensileT, class PartitionT>
requires(D == 2 ||
         D == 3) std::optional<Diagnosis> Solver<S, D, KernelT, EosT, ViscosityT, DensityT,
                                                 IntegratorT, BoundaryT, TransportT, ShiftingT,
                                                 TensileT, PartitionT>::step() {
  if (failure_) return failure_;
  const auto started = std::chrono::steady_clock::now();
  // Without adapt_threads the step runs on the team as it is; the governor stays off.
  const int team = detail::available_threads();
  if (p_.adapt_threads && team != governor_.team()) governor_ = detail::ThreadGovernor(team);
  const int step_threads = p_.adapt_threads ? governor_.threads() : team;
  const detail::ThreadCountScope threads(step_threads);
  if (step_threads == 1 && team > 1) ++counters_.single_thread_steps;
  bool filtered = false;
  if (handed_) detail::require_handed_state(s_, grid_, p_.domain);
  sort_fluid();
  evaluations_in_step_ = 0;
  stale_lists_.reset();
  const S dt = c_.integrator.step(*this);
  bound_boundary_density();
  // the shift from the sums of the step's last rate evaluation (as DualSPHysics' corrector)
  if constexpr (uses_shifting) detail::apply_shifting(c_.shifting, s_, dt);
  // the halo's copies took the step with incomplete sums: they are set to their owners' state
  if constexpr (distributed) part_.refresh_halo(s_);
  // A particle that moved beyond skin/2 in the step (or its shift) leaves the lists short of
  // its neighbours for what follows (the filter, probes): they are built again, and the step,
  // whose evaluations saw valid lists, stands.
  if (!on_every_rank(detail::within_moves(s_, skin_ * skin_ / 4)) &&
      on_every_rank(detail::finite_positions(s_))) {
    ++counters_.skin_sorts;
    sort_fluid();
  }
  last_dt_ = dt;
  time_ += double(dt);
  ++counters_.steps;
  if constexpr (DensityT::reinitialises) {
    if (counters_.steps % c_.density.period() == 0) {
      reinitialise_density();
      if constexpr (distributed) part_.refresh_halo(s_);
      filtered = true;
    }
  }
  failure_ = check(dt);
  // (the integrator asked for x(), v() and rho(); what it wrote needs no check)
  handed_ = false;
  // A filtered step costs more than its neighbours, and the first includes set-up: neither is
  // compared.
  const std::chrono::duration<double> took = std::chrono::steady_clock::now() - started;
  governor_.record(took.count(), !filtered && counters_.steps > 1);
  return failure_;
}

template <std::floating_point S, int D, KernelFor<S, D> KernelT, EquationOfState EosT,
          ViscosityFor<D> ViscosityT, DensityTreatmentFor<D> DensityT,
          IntegratorFor<S, D> IntegratorT, BoundaryFor<D> BoundaryT, TransportCorrection TransportT,
          ParticleShifting<D> ShiftingT, TensileTreatment TensileT, class PartitionT>
requires(D == 2 ||
         D == 3) void Solver<S, D, KernelT, EosT, ViscosityT, DensityT, IntegratorT, BoundaryT,
                             TransportT, ShiftingT, TensileT,
                             PartitionT>::reinitialise_density() requires(DensityT::reinitialises) {
  ++counters_.filter_applications;
  counters_.mls_fallbacks +=
      over_ranks(detail::filter_pass<D>(c_.density, c_.kernel, s_, grid_, radius_, p_.h, mass_));
}

template <std::floating_point S, int D, KernelFor<S, D> KernelT, EquationOfState EosT,
          ViscosityFor<D> ViscosityT, DensityTreatmentFor<D> DensityT,
          IntegratorFor<S, D> IntegratorT, BoundaryFor<D> BoundaryT, TransportCorrection TransportT,
          ParticleShifting<D> ShiftingT, TensileTreatment TensileT, class PartitionT>
requires(D == 2 ||
         D == 3) void Solver<S, D, KernelT, EosT, ViscosityT, DensityT, IntegratorT, BoundaryT,
                             TransportT, ShiftingT, TensileT, PartitionT>::sort_fluid() {
  detail::wrap_periodic(s_, p_.domain);
  plane_.reflect(s_);
  if constexpr (distributed) part_.redistribute(s_, grid_, c_.integrator);
  s_.sort_fluid(grid_);
  c_.integrator.reorder(s_.full_order);
  if constexpr (distributed) part_.after_sort(s_, grid_);
  plane_.rebuild_ghosts(s_, grid_, radius_ + skin_);
}

/// \endcond

}  // namespace sph
