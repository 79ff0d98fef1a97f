#pragma once
/// \file
/// Point interpolation of the fluid for probes: the kernel sum (the interpolated fluid fraction)
/// and Shepard interpolation of a particle field. A probe point is a Vec<double, D> whatever
/// the solver's scalar type: probe geometry is computed in double and rounded to the solver's
/// scalar once; every term is evaluated in that scalar and summed in double, in the order
/// Solver::for_each_near visits the particles. Solver is an sph::Solver (or any type with its
/// for_each_near, is_boundary, density, particle_mass and components().kernel).
#include <cmath>
#include <cstddef>
#include <optional>
#include <sph/core/error.hpp>
#include <sph/core/types.hpp>

namespace sph {

namespace detail {

/// Calls f(j, V_j W(|x - x_j|, h)) for every fluid particle j (mirror ghosts included) within
/// the kernel support of x, V_j = m_j / rho_j, the product evaluated in the solver's scalar.
template <class Solver, class F>
void for_each_fluid_weight(const Solver& s, const Vec<double, Solver::dimension>& x, F&& f) {
  using S = typename Solver::scalar_type;
  require(x.allFinite(), "probe point", x.transpose(), "must be finite");
  const auto& kernel = s.components().kernel;
  const S mass = s.particle_mass();
  s.for_each_near(x.template cast<S>(), [&](std::size_t j, const auto&, S r2) {
    if (!s.is_boundary(j)) f(j, double(mass / s.density(j) * kernel.w(std::sqrt(r2))));
  });
}

}  // namespace detail

/// Kernel sum of the fluid at x, the interpolated fluid volume fraction (the denominator of
/// Shepard interpolation):
///
///   phi(x) = sum_b (m_b / rho_b) W(|x - x_b|, h)   over the fluid particles b,
///
/// about 1 inside the water (the kernel's lattice sum), falling to 0 across a free surface
/// and 0 where dry.
template <class Solver>
double fluid_fraction(const Solver& s, const Vec<double, Solver::dimension>& x) {
  double sum = 0;
  detail::for_each_fluid_weight(s, x, [&](std::size_t, double w) { sum += w; });
  return sum;
}

/// Shepard interpolation (Shepard 1968, Proc. 23rd ACM National Conference, 517-524) of a
/// particle field f at x over the fluid particles b, V_b = m_b / rho_b:
///
///   f(x) = sum_b f_b V_b W(|x - x_b|, h) / sum_b V_b W(|x - x_b|, h),
///
/// exact for a constant field, and for a linear one up to the first moment of the kernel sum
/// (zero inside a uniform lattice). field(j) gives f_j for particle index j. Returns
/// std::nullopt where the kernel sum is below min_kernel_sum in [0, 1] (a dry point, or one so
/// near the free surface that a few particles would decide the value).
template <class Solver, class Field>
std::optional<double> shepard_interpolation(const Solver& s,
                                            const Vec<double, Solver::dimension>& x, Field&& field,
                                            double min_kernel_sum) {
  detail::require_in_range("min_kernel_sum", min_kernel_sum, 0.0, 1.0);
  double num = 0, den = 0;
  detail::for_each_fluid_weight(s, x, [&](std::size_t j, double w) {
    num += w * double(field(j));
    den += w;
  });
  if (den < min_kernel_sum || den == 0) return std::nullopt;
  return num / den;
}

}  // namespace sph
