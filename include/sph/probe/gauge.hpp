#pragma once
/// \file
/// Water-level gauge: the height of the water column on a vertical line through the fluid.
#include <cmath>
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>
#include <sph/probe/interpolation.hpp>
#include <vector>

namespace sph {

/// Height of water at a gauge standing on the floor at `foot`: the fluid fraction phi of
/// fluid_fraction integrated along the vertical line (the last axis) through foot, from one
/// support radius R below the floor (the smoothed fraction of the water next to the floor
/// leaks below it) to `top`, by the trapezoidal rule in steps dz = dx/4:
///
///   H = int_{z_f - R}^{top} phi(x, z) dz,   z_f = foot[D - 1],
///
/// the last step ending at or above top. Up to the kernel's lattice sum this is the volume of
/// the fluid particles on the line per unit of floor, sum_b V_b / dx^(D-1): the depth of a
/// still layer (its particles' volume, compressed by their pressure), and 0 on a dry floor.
/// top, above the floor, is where the line ends: above any water, e.g. the top of the tank.
/// Collective in a distributed run: every rank calls it with the same arguments.
template <class Solver>
double water_height(const Solver& s, const Vec<double, Solver::dimension>& foot, double top) {
  constexpr int D = Solver::dimension;
  detail::require(foot.allFinite(), "gauge foot", foot.transpose(), "must be finite");
  const double z0 = foot[D - 1] - double(s.radius());
  const double dz = double(s.parameters().dx) / 4;
  detail::require(std::isfinite(top) && top > foot[D - 1] && (top - z0) / dz <= 1e7, "gauge top",
                  top, "must be finite, above the gauge's foot and within 1e7 dx/4 of it");
  const int n = int(std::ceil((top - z0) / dz));
  Vec<double, D> x = foot;
  // In a distributed run each point is read by the rank that holds its whole neighbourhood,
  // and the others add exact zeros; then every rank sums the line in the same order.
  std::vector<double> phi(std::size_t(n) + 1, 0.0);
  for (int k = 0; k <= n; ++k) {
    x[D - 1] = z0 + k * dz;
    if (s.partition().holds_point(x)) phi[std::size_t(k)] = fluid_fraction(s, x);
  }
  s.partition().sum_over_ranks(phi);
  double height = 0;
  for (int k = 0; k <= n; ++k) {
    const double weight = (k == 0 || k == n) ? 0.5 : 1.0;
    height += weight * phi[std::size_t(k)] * dz;
  }
  return height;
}

}  // namespace sph
