#pragma once
/// \file
/// Umbrella header: every component family of the sph library.

/// \namespace sph
/// The sph library: smoothing kernels, equations of state, neighbour search, viscosity models,
/// density treatments, boundary treatments, time integrators, the weakly compressible SPH
/// solver they are composed into at compile time, scene builders, probes, and checkpoint and
/// VTK output. Internals
/// live in sph::detail and are not part of the API.

/// \mainpage sph API reference
///
/// sph is a header-only C++20 library for weakly compressible Smoothed Particle Hydrodynamics.
/// A sph::Solver is composed at compile time from components, each modelling a concept:
/// a sph::Kernel, a sph::EquationOfState, a sph::Viscosity, a sph::DensityTreatment, an
/// integrator (sph::Integrator), a sph::BoundaryTreatment, a sph::TransportCorrection, a
/// sph::ParticleShifting and a sph::TensileTreatment.
/// Include everything with `#include <sph/sph.hpp>`.
///
/// This reference is generated from the `///` comments of the headers. The user's guide
/// (getting started, architecture, every component with its equation and defaults,
/// validation, performance, writing your own component) is the Markdown under `docs/` in the
/// source tree, starting at `docs/README.md`.
#include <sph/version.hpp>
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>
#include <sph/kernel/concepts.hpp>
#include <sph/kernel/cubic_spline.hpp>
#include <sph/kernel/wendland_c2.hpp>
#include <sph/kernel/wendland_c4.hpp>
#include <sph/eos/concepts.hpp>
#include <sph/eos/linear.hpp>
#include <sph/eos/tait.hpp>
#include <sph/neighbour/concepts.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/neighbour/cell_list.hpp>
#include <sph/neighbour/brute_force.hpp>
#include <sph/viscosity/concepts.hpp>
#include <sph/viscosity/artificial.hpp>
#include <sph/viscosity/laminar.hpp>
#include <sph/viscosity/laminar_sps.hpp>
#include <sph/viscosity/none.hpp>
#include <sph/density/concepts.hpp>
#include <sph/density/none.hpp>
#include <sph/density/shepard.hpp>
#include <sph/density/mls.hpp>
#include <sph/density/delta_sph.hpp>
#include <sph/integrator/concepts.hpp>
#include <sph/integrator/predictor_corrector.hpp>
#include <sph/integrator/verlet.hpp>
#include <sph/integrator/symplectic.hpp>
#include <sph/boundary/concepts.hpp>
#include <sph/boundary/dynamic.hpp>
#include <sph/boundary/modified_dynamic.hpp>
#include <sph/transport/concepts.hpp>
#include <sph/transport/none.hpp>
#include <sph/transport/xsph.hpp>
#include <sph/shifting/concepts.hpp>
#include <sph/shifting/none.hpp>
#include <sph/shifting/fickian.hpp>
#include <sph/tensile/concepts.hpp>
#include <sph/tensile/none.hpp>
#include <sph/tensile/artificial_pressure.hpp>
#include <sph/solver/monitor.hpp>
#include <sph/solver/parameters.hpp>
#include <sph/solver/solver.hpp>
#include <sph/scene/lattice.hpp>
#include <sph/scene/walls.hpp>
#include <sph/scene/hydrostatic.hpp>
#include <sph/probe/interpolation.hpp>
#include <sph/probe/gauge.hpp>
#include <sph/probe/pressure_sensor.hpp>
#include <sph/probe/time_window.hpp>
#include <sph/io/checkpoint.hpp>
#include <sph/io/vtk.hpp>
