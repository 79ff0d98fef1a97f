#pragma once
/// \file
/// The components a solver is composed of, and what the solver counts while it runs.
#include <sph/transport/none.hpp>

namespace sph {

/// The components a solver is composed of, all chosen at compile time.
template <class KernelT, class EosT, class ViscosityT, class DensityT, class IntegratorT,
          class BoundaryT, class TransportT = NoXsph>
struct Components {
  using kernel_type = KernelT;          ///< smoothing kernel
  using eos_type = EosT;                ///< equation of state
  using viscosity_type = ViscosityT;    ///< viscosity
  using density_type = DensityT;        ///< density treatment
  using integrator_type = IntegratorT;  ///< time integrator
  using boundary_type = BoundaryT;      ///< boundary treatment
  using transport_type = TransportT;    ///< transport-velocity correction

  KernelT kernel;          ///< smoothing kernel (sph::Kernel)
  EosT eos;                ///< equation of state (sph::EquationOfState)
  ViscosityT viscosity;    ///< viscosity (sph::Viscosity)
  DensityT density;        ///< density treatment (sph::DensityTreatment)
  IntegratorT integrator;  ///< time integrator (sph::Integrator)
  BoundaryT boundary;      ///< boundary treatment (sph::BoundaryTreatment)
  TransportT transport{};  ///< transport-velocity correction (sph::TransportCorrection)
};

/// Counters of what the solver did.
struct SolverCounters {
  long steps = 0;                    ///< steps taken
  long evaluations = 0;              ///< calls of evaluate_rates()
  long filter_applications = 0;      ///< density re-initialisations (Shepard or MLS)
  long mls_fallbacks = 0;            ///< particles where the filter fell back to a lower order
  double interactions = 0;           ///< candidate pairs within R visited by fluid particles
  double closest_approach = 1e30;    ///< smallest pair distance seen at a rate evaluation, / dx
  double closest_approach_time = 0;  ///< when it was seen [s]
};

}  // namespace sph
