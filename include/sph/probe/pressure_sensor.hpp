#pragma once
/// \file
/// Wall pressure sensor: the fluid pressure on a wall or an obstacle face.
#include <cmath>
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>
#include <sph/probe/interpolation.hpp>

namespace sph {

/// How wall_pressure reads a sensor.
struct WallPressureSettings {
  /// Distance from the wall along its normal, in smoothing lengths, in [0, 3]: 1.5 h with
  /// dynamic boundary particles, as DualSPHysics' MeasureTool is used for wall pressure (the
  /// kernel support there reaches into the wall particles by less than 0.5 h).
  double offset_h = 1.5;
  /// Kernel sum below which the point counts as dry (p = 0), in [0, 1]: 0.5, the threshold
  /// of DualSPHysics' MeasureTool, so that a few splash particles do not make a reading.
  double min_kernel_sum = 0.5;
};

/// Pressure at a sensor at `position` on a wall whose unit normal `normal` points into the
/// fluid: the Shepard interpolation (shepard_interpolation) of the fluid particles' pressures
/// at the point offset_h smoothing lengths into the fluid,
///
///   x = position + offset_h h normal,   p = sum_b p_b V_b W(|x - x_b|, h) / sum_b V_b W(|x - x_b|,
///   h),
///
/// over the fluid particles only (the wall particles' pressures are not part of the fluid's).
/// 0 where x is dry: a kernel sum below min_kernel_sum. Collective in a distributed run.
template <class Solver>
double wall_pressure(const Solver& s, const Vec<double, Solver::dimension>& position,
                     const Vec<double, Solver::dimension>& normal,
                     const WallPressureSettings& settings = {}) {
  constexpr int D = Solver::dimension;
  detail::require(std::abs(normal.norm() - 1) < 1e-6, "sensor normal length", normal.norm(),
                  "must be 1 (a unit vector into the fluid)");
  detail::require_in_range("sensor offset_h", settings.offset_h, 0.0, 3.0);
  detail::require_in_range("min_kernel_sum", settings.min_kernel_sum, 0.0, 1.0);
  const double off = settings.offset_h * double(s.parameters().h);
  Vec<double, D> x;
  for (int d = 0; d < D; ++d) x[d] = position[d] + off * normal[d];
  // The numerator and the kernel sum of shepard_interpolation, read by the rank that holds the
  // point's neighbourhood (in a distributed run; the others add exact zeros).
  double sums[2] = {0.0, 0.0};
  if (s.partition().holds_point(x)) {
    detail::for_each_fluid_weight(s, x, [&](std::size_t j, double w) {
      sums[0] += w * double(s.pressure(j));
      sums[1] += w;
    });
  }
  s.partition().sum_over_ranks(sums);
  if (sums[1] < settings.min_kernel_sum || sums[1] == 0) return 0.0;
  return sums[0] / sums[1];
}

}  // namespace sph
