#pragma once
/// \file
/// No viscosity: the inviscid Euler equations.
#include <concepts>
#include <sph/viscosity/concepts.hpp>

namespace sph {

/// No viscosity: the momentum equation keeps only the pressure term (and gravity), the Euler
/// equations of an inviscid fluid. It is what ArtificialViscosity with alpha = 0 computes
/// (Pi_ab = 0 for every pair), without evaluating Pi_ab: the pair loop compiles without the
/// viscous term, so a scene that composes no viscosity pays for none. A weakly compressible
/// scheme run this way needs another source of numerical dissipation to stay stable, as the
/// delta-SPH density diffusion of Molteni & Colagrossi (2009) and particle shifting give the
/// library's recommended dam-break composition (docs/validation.md, case 13).
template <std::floating_point S>
struct NoViscosity {
  using scalar_type = S;                       ///< Scalar type of every term.
  static constexpr bool has_pi = false;        ///< No term in the pressure part.
  static constexpr bool has_lambda = false;    ///< No term along v_ab.
  static constexpr bool uses_sps = false;      ///< No sub-particle-scale stress.
  static constexpr const char* name = "none";  ///< Short name of the component.

  /// {0, 0}: no viscous term, whatever the pair.
  ViscousTerms<S> terms(const PairState<S>&) const { return {S(0), S(0)}; }
  /// 0: no viscous time-step limit.
  S kinematic_viscosity() const { return S(0); }
};

}  // namespace sph
