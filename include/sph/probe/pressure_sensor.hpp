#pragma once
/// \file
/// Wall pressure sensor: the fluid pressure on a wall or an obstacle face.
#include <cmath>
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>
#include <sph/probe/interpolation.hpp>

namespace sph {

/// Pressure at a sensor at `position` on a wall whose unit normal `normal` points into the
/// fluid: the Shepard interpolation (shepard_interpolation) of the fluid particles' pressures
/// at the point one smoothing length into the fluid,
///
///   x = position + h normal,   p = sum_b p_b V_b W(|x - x_b|, h) / sum_b V_b W(|x - x_b|, h),
///
/// the closest point to the wall where the fluid's kernel support is not cut by it (the wall
/// particles' pressures are not part of the fluid's). 0 where x is dry: a kernel sum below
/// min_kernel_sum in [0, 1].
template <class Solver>
double wall_pressure(const Solver& s, const Vec<double, Solver::dimension>& position,
                     const Vec<double, Solver::dimension>& normal, double min_kernel_sum = 0.1) {
  constexpr int D = Solver::dimension;
  detail::require(std::abs(normal.norm() - 1) < 1e-6, "sensor normal length", normal.norm(),
                  "must be 1 (a unit vector into the fluid)");
  const double off = double(s.parameters().h);
  Vec<double, D> x;
  for (int d = 0; d < D; ++d) x[d] = position[d] + off * normal[d];
  const auto p = shepard_interpolation(
      s, x, [&](std::size_t j) { return s.pressure(j); }, min_kernel_sum);
  return p ? *p : 0.0;
}

}  // namespace sph
