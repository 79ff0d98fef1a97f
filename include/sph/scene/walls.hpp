#pragma once
/// \file
/// Boundary particles of tank walls (closed or open top) and box obstacles, in 2D and 3D, as
/// layers of the lattice of scene/lattice.hpp: the wall surface lies half way between the last
/// fluid layer and the first boundary layer.
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>
#include <sph/scene/lattice.hpp>
#include <vector>

namespace sph {

/// Boundary particles of a tank whose inside is box b: `layers` layers of spacing dx outside
/// every face, i.e. the lattice of [lo - layers dx, hi + layers dx] without the points inside
/// b; with open_top the face at the top of the last axis has none and the side walls stop at
/// its height.
template <std::floating_point S, int D>
std::vector<Vec<S, D>> tank_walls(const Box<S, D>& b, S dx, int layers, bool open_top) {
  detail::require(layers >= 1 && layers <= 10, "layers", layers, "must be in [1, 10]");
  const S t = S(layers) * dx;
  Vec<S, D> lo = b.lo.array() - t;
  Vec<S, D> hi = b.hi.array() + t;
  if (open_top) hi[D - 1] = b.hi[D - 1];
  std::vector<Vec<S, D>> out;
  detail::for_each_lattice_point<S, D>(lo, hi, dx, [&](const Vec<S, D>& p) {
    const bool inside = (p.array() > b.lo.array()).all() && (p.array() < b.hi.array()).all();
    if (!inside) out.push_back(p);
  });
  return out;
}

/// Boundary particles of a solid box obstacle: the points of the lattice filling b that lie
/// within layers dx of a face, without the bottom face when it stands on a floor (on_floor).
template <std::floating_point S, int D>
std::vector<Vec<S, D>> box_obstacle(const Box<S, D>& b, S dx, int layers, bool on_floor) {
  detail::require(layers >= 1 && layers <= 10, "layers", layers, "must be in [1, 10]");
  const S t = S(layers) * dx;
  std::vector<Vec<S, D>> out;
  detail::for_each_lattice_point<S, D>(b.lo, b.hi, dx, [&](const Vec<S, D>& p) {
    bool shell = false;
    for (int d = 0; d < D; ++d) {
      const bool low_face = p[d] - b.lo[d] < t && !(on_floor && d == D - 1);
      if (low_face || b.hi[d] - p[d] < t) shell = true;
    }
    if (shell) out.push_back(p);
  });
  return out;
}

}  // namespace sph
