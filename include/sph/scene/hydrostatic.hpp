#pragma once
/// \file
/// Water at rest in hydrostatic equilibrium: the densities a scene of still water starts from,
/// so that it does not fall onto its walls and ring.
#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstddef>
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>
#include <sph/eos/concepts.hpp>
#include <sph/solver/parameters.hpp>
#include <string>

namespace sph {

/// Density of still water at height z under a free surface at surface_z, gravity g along -z:
/// the hydrostatic pressure p = rho0 g (surface_z - z), mapped to a density by the inverse of
/// the equation of state, rho = eos.density(p). Above the surface p < 0 and rho < rho0.
template <InvertibleEquationOfState Eos, std::floating_point S>
S hydrostatic_density(const Eos& eos, S g, S surface_z, S z) {
  detail::require_positive("g", g);
  return eos.density(eos.rest_density() * g * (surface_z - z));
}

/// Starts the particles of init as water at rest under a free surface at height `surface`
/// along the last axis (gravity g along -x_{D-1}), from the hydrostatic pressure
/// p(z) = rho0 g (surface - z) of hydrostatic_density:
///
///   rho_a = eos.density(rho0 g (surface - z_a))                 every fluid particle a,
///   rho_b = eos.density(rho0 g (surface - min(z_b, surface)))   boundary particles with wet(x_b),
///   rho_b = rho0                                                the other boundary particles,
///
/// so that dynamic boundary particles (Crespo, Gomez-Gesteira & Dalrymple 2007, Comput. Mater.
/// Continua 5:173) under and beside the water carry its pressure, and those above its surface
/// p = 0. wet(x) says which boundary particles touch the water (the walls under and beside
/// it); fluid particles must lie at or below the surface. Replaces init.fluid_density and
/// init.boundary_density.
template <InvertibleEquationOfState Eos, std::floating_point S, int D, class Wet>
requires std::predicate < const Wet&, const Vec<S, D>
& > void set_hydrostatic_densities(InitialParticles<S, D>& init, const Eos& eos, S g, S surface,
                                   const Wet& wet) {
  detail::require_positive("g", g);
  detail::require(std::isfinite(surface), "surface", surface, "must be finite");
  for (std::size_t k = 0; k < init.fluid.size(); ++k) {
    if (!(init.fluid[k][D - 1] <= surface)) {
      detail::require(false, "fluid[" + std::to_string(k) + "] height", init.fluid[k][D - 1],
                      "must be <= surface = " + detail::format_value(surface));
    }
  }
  init.fluid_density.clear();
  init.fluid_density.reserve(init.fluid.size());
  for (const Vec<S, D>& p : init.fluid) {
    init.fluid_density.push_back(hydrostatic_density(eos, g, surface, p[D - 1]));
  }
  init.boundary_density.clear();
  init.boundary_density.reserve(init.boundary.size());
  for (const Vec<S, D>& p : init.boundary) {
    init.boundary_density.push_back(
        wet(p) ? hydrostatic_density(eos, g, surface, std::min(p[D - 1], surface))
               : eos.rest_density());
  }
}

/// set_hydrostatic_densities with every boundary particle wet: a tank filled wall to wall.
template <InvertibleEquationOfState Eos, std::floating_point S, int D>
void set_hydrostatic_densities(InitialParticles<S, D>& init, const Eos& eos, S g, S surface) {
  set_hydrostatic_densities(init, eos, g, surface, [](const Vec<S, D>&) { return true; });
}

}  // namespace sph
