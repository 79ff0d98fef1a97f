#pragma once
// From a scene to the solver's input: the particles of the tank, its obstacles and the water
// column at rest, and the solver parameters of a run.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <sph/sph.hpp>
#include <utility>
#include <vector>

#include "options.hpp"
#include "scene.hpp"

namespace dambreak {

using S = float;
constexpr int D = 3;
using Vector = sph::Vec<S, D>;

/// The wall layers a run builds: the scene's wall_layers, and with ghost_nodes (mDBC) at least
/// the layers that hold the kernel support 2h of a particle at the wall surface
/// (sph::wall_layers_for: 3 at h = 1.3 dx), as the modified dynamic boundary assumes.
inline int wall_layers(const Scene& sc, S dx, S h, bool ghost_nodes) {
  return ghost_nodes ? std::max(sc.wall_layers, sph::wall_layers_for(S(2) * h, dx))
                     : sc.wall_layers;
}

/// Fluid and boundary particles of a scene at spacing dx: the tank's floor and walls (open
/// top, up to the scene's wall_top()) and the obstacles, each `layers` layers of dynamic
/// boundary particles (wall_layers), and the water column at its hydrostatic density. With
/// half_reach > 0 only the half y < width/2 is kept: fluid below the symmetry plane, and boundary
/// particles up to half_reach beyond it, which see the fluid's mirror images. With ghost_nodes
/// (mDBC) every boundary particle gets its ghost offset and the obstacles are solid (no fluid can
/// get into a hollow shell). Water inside an obstacle, or within dx/2 of its faces, is left out, so
/// that it starts at least dx from the obstacle's particles (the fluid may then be empty: run_scene
/// refuses that, by name).
inline sph::InitialParticles<S, D> scene_particles(const Scene& sc, S dx, const sph::Tait<S>& eos,
                                                   int layers, S half_reach = 0,
                                                   bool ghost_nodes = false) {
  auto vec = [](const Point& p) { return Vector(S(p[0]), S(p[1]), S(p[2])); };
  sph::InitialParticles<S, D> init;
  sph::Box<S, D> water{vec(sc.water_min), vec(sc.water_max)};
  const S depth = S(sc.water_depth()), g = S(sc.g);
  if (half_reach > 0) {
    // The half's fluid lattice is anchored at the plane, rows at y = w/2 - (k + 1/2) dx, so
    // that a row and its mirror image are dx apart across the plane.
    const S plane = S(sc.tank[1] / 2);
    const S rows = std::floor((plane - water.lo[1]) / dx + S(1e-4));
    water.lo[1] = plane - rows * dx;
    water.hi[1] = plane;
  }
  init.fluid = sph::fill_box(water, dx);
  for (const auto& o : sc.obstacles) {
    const Vector margin = Vector::Constant(dx / 2);
    sph::remove_inside(init.fluid, sph::Box<S, D>{vec(o.min) - margin, vec(o.max) + margin});
  }
  // Keeps the boundary particles (and their ghost offsets) for which keep(p) holds.
  auto keep_boundary = [&](auto keep) {
    std::vector<Vector> kept, kept_offsets;
    for (std::size_t k = 0; k < init.boundary.size(); ++k) {
      if (!keep(init.boundary[k])) continue;
      kept.push_back(init.boundary[k]);
      if (ghost_nodes) kept_offsets.push_back(init.boundary_ghost_offset[k]);
    }
    init.boundary = std::move(kept);
    init.boundary_ghost_offset = std::move(kept_offsets);
  };
  const sph::Box<S, D> tank{Vector(0, 0, 0), vec(sc.tank)};
  init.boundary = sph::tank_walls(tank, dx, layers, true);
  if (ghost_nodes) init.boundary_ghost_offset = sph::ghost_offsets_inside(tank, init.boundary);
  // The walls stop at the scene's wall_height: the rows above it are left out of the lattice
  // of the whole tank, so that the rest are where they would be without it.
  const S wall_top = S(sc.wall_top());
  keep_boundary([&](const Vector& p) { return p[2] <= wall_top; });
  for (const auto& o : sc.obstacles) {
    const sph::Box<S, D> b{vec(o.min), vec(o.max)};
    const auto box = ghost_nodes ? sph::fill_box(b, dx) : sph::box_obstacle(b, dx, layers, true);
    init.boundary.insert(init.boundary.end(), box.begin(), box.end());
    if (ghost_nodes) {
      const auto offsets = sph::ghost_offsets_outside(b, box, true);
      init.boundary_ghost_offset.insert(init.boundary_ghost_offset.end(), offsets.begin(),
                                        offsets.end());
    }
  }
  if (half_reach > 0) {
    const S plane = S(sc.tank[1] / 2);
    keep_boundary([&](const Vector& p) { return p[1] <= plane + half_reach; });
  }
  // Walls beside the still water start at its hydrostatic density, so the reservoir is at rest:
  // the water's box, widened by the wall thickness on each side where it touches the tank.
  Point lo = sc.water_min, hi = sc.water_max;
  const double wall = (layers + 1) * double(dx);
  for (std::size_t k = 0; k < 2; ++k) {
    if (lo[k] <= 0) lo[k] = -wall;
    if (hi[k] >= sc.tank[k]) hi[k] = sc.tank[k] + wall;
  }
  sph::set_hydrostatic_densities(init, eos, g, depth, [&](const Vector& p) {
    return p[0] > S(lo[0]) && p[0] < S(hi[0]) && p[1] > S(lo[1]) && p[1] < S(hi[1]) && p[2] < depth;
  });
  return init;
}

/// Spacing that gives about `particles` particles in total (fluid + boundary), by bisection.
inline double dx_for_particles(const Scene& sc, double particles) {
  const sph::Tait<S> eos(S(sc.rho0), S(sc.sound_speed()));
  double lo = 0.004, hi = 0.2;
  for (int it = 0; it < 30; ++it) {
    const double mid = std::sqrt(lo * hi);
    const auto init = scene_particles(sc, S(mid), eos, sc.wall_layers);
    const double n = double(init.fluid.size() + init.boundary.size());
    (n > particles ? lo : hi) = mid;
  }
  return std::sqrt(lo * hi);
}

/// The solver parameters of a run at spacing dx and smoothing length h over the scene's
/// particles: the scene's fluid, the monitor's limits, a domain 4 h beyond the tank (1.6 times
/// its height, for splashes), the open top's spill limits (fluid beyond the outermost wall
/// particles and above the highest is removed as spilled, MonitorSettings::spill_height) and,
/// with --half, the symmetry plane y = width/2 (nothing spills across it).
inline sph::SolverParameters<S, D> solver_parameters(const Options& o, S dx, S h, S c0,
                                                     const sph::InitialParticles<S, D>& particles) {
  const Scene& sc = o.scene;
  sph::SolverParameters<S, D> par;
  par.dx = dx;
  par.h = h;
  par.rho0 = S(sc.rho0);
  par.c0 = c0;
  par.gravity = Vector(0, 0, S(-sc.g));
  par.courant = S(o.courant);
  par.adapt_threads = o.adapt_threads;
  par.monitor.min_distance_fraction = o.min_distance;
  par.monitor.density_band = o.density_band;
  par.monitor.max_excluded = std::size_t(o.exclude_max);
  const S margin = S(4) * h;
  par.domain.lo = Vector(-margin, -margin, -margin);
  par.domain.hi = Vector(S(sc.tank[0]) + margin, S(sc.tank[1]) + margin, S(1.6 * sc.tank[2]));
  // (the obstacles stand inside the tank and below its walls' top: the extent of all boundary
  // particles is the walls')
  if (!particles.boundary.empty()) {
    par.monitor.spill_lo = {INFINITY, INFINITY};
    par.monitor.spill_hi = {-INFINITY, -INFINITY};
    par.monitor.spill_height = -INFINITY;
    for (const Vector& b : particles.boundary) {
      for (std::size_t d = 0; d < 2; ++d) {
        par.monitor.spill_lo[d] = std::min(par.monitor.spill_lo[d], double(b[int(d)]));
        par.monitor.spill_hi[d] = std::max(par.monitor.spill_hi[d], double(b[int(d)]));
      }
      par.monitor.spill_height = std::max(par.monitor.spill_height, double(b[2]));
    }
  }
  if (o.half) {
    par.domain.hi[1] = S(sc.tank[1] / 2) + margin;
    par.symmetry_axis = 1;
    par.symmetry_position = S(sc.tank[1] / 2);
    par.monitor.spill_hi[1] = INFINITY;
  }
  return par;
}

}  // namespace dambreak
