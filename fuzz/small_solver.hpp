#pragma once
/// \file
/// The small solver the checkpoint fuzz target loads states into, and its seed generator
/// writes states of: a 2D water column (0.1 m x 0.15 m, dx = 2.5 cm, 24 fluid and 136
/// boundary particles) in a 0.3 m tank, Verlet (the integrator with history between steps,
/// a first-order step every 3), artificial viscosity, XSPH, up to 2 fluid particles
/// removable by the monitor (so a state may hold exclusion records).
#include <sph/sph.hpp>

namespace sph_fuzz {

using S = float;
constexpr int D = 2;
using V = sph::Vec<S, D>;
using SmallSolver =
    sph::Solver<S, D, sph::WendlandC2<S, D>, sph::Tait<S>, sph::ArtificialViscosity<S>,
                sph::NoDensityTreatment, sph::Verlet<S, D>, sph::DynamicBoundary<S>, sph::Xsph<S>>;

/// A freshly constructed small solver (t = 0).
inline SmallSolver make_small_solver() {
  const S dx = S(0.025), h = S(1.3) * dx, c0 = S(15);
  sph::SolverParameters<S, D> par;
  par.dx = dx;
  par.h = h;
  par.rho0 = S(1000);
  par.c0 = c0;
  par.gravity = V(0, S(-9.81));
  par.domain.lo = V(S(-0.1), S(-0.1));
  par.domain.hi = V(S(0.4), S(0.5));
  par.monitor.max_excluded = 2;
  par.adapt_threads = false;
  sph::InitialParticles<S, D> init;
  init.fluid = sph::fill_box(sph::Box<S, D>{V(0, 0), V(S(0.1), S(0.15))}, dx);
  init.boundary = sph::tank_walls(sph::Box<S, D>{V(0, 0), V(S(0.3), S(0.3))}, dx, 2, true);
  typename SmallSolver::ComponentsType components{
      sph::WendlandC2<S, D>(h),
      sph::Tait<S>(S(1000), c0),
      sph::ArtificialViscosity<S>({.alpha = S(0.1), .h = h, .c0 = c0}),
      sph::NoDensityTreatment{},
      sph::Verlet<S, D>(3),
      sph::DynamicBoundary<S>(S(1000)),
      sph::Xsph<S>(S(0.5))};
  return SmallSolver(components, par, init);
}

}  // namespace sph_fuzz
