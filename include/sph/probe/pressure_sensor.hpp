#pragma once
/// \file
/// Wall pressure sensor: the fluid pressure on a wall or an obstacle face.
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>
#include <sph/probe/interpolation.hpp>
#include <vector>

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
  /// Diameter of the transducer's face in metres, in [0, 1]: 0 reads the point at its centre;
  /// above 0, the area mean over the face (a disc in 3D, a segment in 2D) of the point readings,
  /// a dry point counting as 0, as a transducer integrates the pressure over its face.
  double face_diameter = 0;
};

namespace detail {

/// A point of a sensor's face and the share of the face's area (its length in 2D) it stands for.
template <int D>
struct FacePoint {
  Vec<double, D> offset;  // from the face's centre, in the face's plane
  double weight;          // the shares add up to 1
};

/// The points wall_pressure averages over a face of diameter d > 0 normal to the unit vector
/// n, spaced at most h/2 (R >= 2 rings or segments a side, R = max(2, ceil(d / h)), spacing
/// Delta = d / (2R)): the midpoint rule on a partition of the face into cells. In 2D the cells
/// are the segments [(k - 1/2) Delta, (k + 1/2) Delta] along the tangent, k = -R..R, cut at
/// +-d/2, a point at each cell's centre. In 3D they are the centre disc of radius Delta/2 and
/// the annuli [(j - 1/2) Delta, (j + 1/2) Delta] cut at d/2, j = 1..R, each split into 6j equal
/// sectors with a point at the sector's mid-angle and at the annulus' root-mean-square radius,
/// so that the points have the face's area and its second moment up to the centre disc's
/// (a relative error of 1 / (16 R^4) in the mean of r^2). A field linear over the face
/// averages to its value at the centre, exactly.
template <int D>
std::vector<FacePoint<D>> face_points(const Vec<double, D>& n, double d, double h) {
  static_assert(D == 2 || D == 3, "a sensor's face is a segment in 2D or a disc in 3D");
  const int rings = std::max(2, int(std::ceil(d / h)));
  const double delta = d / (2 * rings);
  std::vector<FacePoint<D>> points;
  if constexpr (D == 2) {
    const Vec<double, 2> t(-n[1], n[0]);
    for (int k = -rings; k <= rings; ++k) {
      const double inner = std::max(std::abs(k) - 0.5, 0.0) * delta;
      const double outer = std::min(std::abs(k) + 0.5, double(rings)) * delta;
      const double mid = k == 0 ? 0.0 : (k > 0 ? 1 : -1) * (inner + outer) / 2;
      const double length = k == 0 ? delta : outer - inner;
      points.push_back({mid * t, length / d});
    }
  } else {
    // Two unit tangents: n crossed with the axis least aligned with it, and n crossed with that.
    int axis = 0;
    for (int a = 1; a < 3; ++a) {
      if (std::abs(n[a]) < std::abs(n[axis])) axis = a;
    }
    const Vec<double, 3> t1 = n.cross(Vec<double, 3>::Unit(axis)).normalized();
    const Vec<double, 3> t2 = n.cross(t1);
    const double area = d * d / 4;  // pi (d/2)^2, pi left out of every share
    points.push_back({Vec<double, 3>::Zero(), delta * delta / 4 / area});
    for (int j = 1; j <= rings; ++j) {
      const double inner = (j - 0.5) * delta;
      const double outer = std::min(j + 0.5, double(rings)) * delta;
      const double radius = std::sqrt((inner * inner + outer * outer) / 2);
      const double share = (outer * outer - inner * inner) / area / (6 * j);
      for (int m = 0; m < 6 * j; ++m) {
        const double angle = 2 * std::numbers::pi * (m + 0.5) / (6 * j);
        points.push_back({radius * (std::cos(angle) * t1 + std::sin(angle) * t2), share});
      }
    }
  }
  return points;
}

}  // namespace detail

/// Pressure at a sensor at `position` on a wall whose unit normal `normal` points into the
/// fluid: the Shepard interpolation (shepard_interpolation) of the fluid particles' pressures
/// at the point offset_h smoothing lengths into the fluid,
///
///   x = position + offset_h h normal,
///   p(x) = sum_b p_b V_b W(|x - x_b|, h) / sum_b V_b W(|x - x_b|, h),
///
/// over the fluid particles only (the wall particles' pressures are not part of the fluid's),
/// and 0 where x is dry: a kernel sum below min_kernel_sum. With a face_diameter d > 0, the
/// area mean over the face, sum_k a_k p(x + y_k), of the readings at the points y_k of the
/// face (detail::face_points, shares a_k adding up to 1), each offset as x is. Collective in a
/// distributed run.
template <class Solver>
double wall_pressure(const Solver& s, const Vec<double, Solver::dimension>& position,
                     const Vec<double, Solver::dimension>& normal,
                     const WallPressureSettings& settings = {}) {
  constexpr int D = Solver::dimension;
  detail::require(std::abs(normal.norm() - 1) < 1e-6, "sensor normal length", normal.norm(),
                  "must be 1 (a unit vector into the fluid)");
  detail::require_in_range("sensor offset_h", settings.offset_h, 0.0, 3.0);
  detail::require_in_range("min_kernel_sum", settings.min_kernel_sum, 0.0, 1.0);
  detail::require_in_range("sensor face_diameter", settings.face_diameter, 0.0, 1.0);
  const double h = double(s.parameters().h);
  const double off = settings.offset_h * h;
  Vec<double, D> x;
  for (int d = 0; d < D; ++d) x[d] = position[d] + off * normal[d];
  const std::vector<detail::FacePoint<D>> face =
      settings.face_diameter > 0 ? detail::face_points<D>(normal, settings.face_diameter, h)
                                 : std::vector<detail::FacePoint<D>>{{Vec<double, D>::Zero(), 1}};
  // The numerator and the kernel sum of shepard_interpolation at each point, read by the rank
  // that holds the point's neighbourhood (in a distributed run; the others add exact zeros).
  std::vector<double> sums(2 * face.size(), 0.0);
  for (std::size_t k = 0; k < face.size(); ++k) {
    const Vec<double, D> at = x + face[k].offset;
    if (!s.partition().holds_point(at)) continue;
    detail::for_each_fluid_weight(s, at, [&](std::size_t j, double w) {
      sums[2 * k] += w * double(s.pressure(j));
      sums[2 * k + 1] += w;
    });
  }
  s.partition().sum_over_ranks(sums);
  double p = 0;
  for (std::size_t k = 0; k < face.size(); ++k) {
    const double kernel_sum = sums[2 * k + 1];
    if (kernel_sum < settings.min_kernel_sum || kernel_sum == 0) continue;
    p += face[k].weight * (sums[2 * k] / kernel_sum);
  }
  return p;
}

}  // namespace sph
