#pragma once
/// \file
/// The components a solver is composed of, and what the solver counts while it runs.
#include <concepts>
#include <sph/boundary/concepts.hpp>
#include <sph/density/concepts.hpp>
#include <sph/eos/concepts.hpp>
#include <sph/integrator/concepts.hpp>
#include <sph/kernel/concepts.hpp>
#include <sph/shifting/concepts.hpp>
#include <sph/shifting/none.hpp>
#include <sph/tensile/concepts.hpp>
#include <sph/tensile/none.hpp>
#include <sph/transport/concepts.hpp>
#include <sph/transport/none.hpp>
#include <sph/viscosity/concepts.hpp>

namespace sph {

/// A kernel for a D-dimensional solver with scalar S.
template <class K, class S, int D>
concept KernelFor = Kernel<K> &&(K::dimension == D) && std::same_as<typename K::scalar_type, S>;

/// A viscosity a D-dimensional solver can run: with uses_sps, an SpsViscosity in D dimensions.
template <class V, int D>
concept ViscosityFor = Viscosity<V> &&(!V::uses_sps || SpsViscosity<V, D>);

/// A density treatment a D-dimensional solver can run: a filter is a DensityFilter in D
/// dimensions, a diffusion term a DensityDiffusion.
template <class F, int D>
concept DensityTreatmentFor = DensityTreatment<F> &&
    (!F::reinitialises || DensityFilter<F, D>)&&(!F::diffuses || DensityDiffusion<F>);

/// An integrator that advances a D-dimensional system with scalar S (checked against
/// detail::IntegrableArchetype, since the solver type is not complete where it is checked).
template <class I, class S, int D>
concept IntegratorFor = Integrator<I, detail::IntegrableArchetype<S, D>>;

/// The components a solver is composed of, all chosen at compile time.
template <class KernelT, class EosT, class ViscosityT, class DensityT, class IntegratorT,
          class BoundaryT, class TransportT = NoXsph, class ShiftingT = NoShifting,
          class TensileT = NoTensileCorrection>
struct Components {
  using kernel_type = KernelT;          ///< smoothing kernel
  using eos_type = EosT;                ///< equation of state
  using viscosity_type = ViscosityT;    ///< viscosity
  using density_type = DensityT;        ///< density treatment
  using integrator_type = IntegratorT;  ///< time integrator
  using boundary_type = BoundaryT;      ///< boundary treatment
  using transport_type = TransportT;    ///< transport-velocity correction
  using shifting_type = ShiftingT;      ///< particle shifting
  using tensile_type = TensileT;        ///< tensile correction of the pressure term

  KernelT kernel;          ///< smoothing kernel (sph::Kernel)
  EosT eos;                ///< equation of state (sph::EquationOfState)
  ViscosityT viscosity;    ///< viscosity (sph::Viscosity)
  DensityT density;        ///< density treatment (sph::DensityTreatment)
  IntegratorT integrator;  ///< time integrator (sph::Integrator)
  BoundaryT boundary;      ///< boundary treatment (sph::BoundaryTreatment)
  TransportT transport{};  ///< transport-velocity correction (sph::TransportCorrection)
  ShiftingT shifting{};    ///< particle shifting (sph::ParticleShifting)
  TensileT tensile{};      ///< tensile correction of the pressure term (sph::TensileTreatment)
};

/// Counters of what the solver did.
struct SolverCounters {
  long steps = 0;                    ///< steps taken
  long evaluations = 0;              ///< calls of evaluate_rates()
  long filter_applications = 0;      ///< density re-initialisations (Shepard or MLS)
  long mls_fallbacks = 0;            ///< particle filterings that fell back (MLS: to Shepard)
  double interactions = 0;           ///< candidate pairs within R visited by fluid particles
  double closest_approach = 1e30;    ///< smallest pair distance seen at a rate evaluation, / dx
  double closest_approach_time = 0;  ///< when it was seen [s]
  /// extra sorts after a step (with its shift) took a particle beyond skin/2 of its cell
  long skin_sorts = 0;
  /// steps run on one thread of a larger team, by the thread governor's choice or its probes
  /// (SolverParameters::adapt_threads)
  long single_thread_steps = 0;
};

}  // namespace sph
