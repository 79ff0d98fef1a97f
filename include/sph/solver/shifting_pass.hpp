#pragma once
/// \file
/// Particle shifting at the end of a step: each fluid particle's concentration gradient and
/// divergence of position (ShiftSums) come from the step's last rate evaluation, which sums them
/// over the fluid, boundary and ghost neighbours it gathers anyway (fluid_pair.hpp), and the
/// shifting law turns them into a displacement added to the position here. The law is the
/// shifting component's (ShiftingLaw::displacement). Also the checks of the positions a sort
/// needs.
#include <cmath>
#include <cstddef>
#include <sph/shifting/concepts.hpp>

namespace sph::detail {

/// Adds to every fluid position of s the displacement of the shifting law from its sums
/// (s.shift_sums, of the last rate evaluation), its speed |v| now and the step dt.
template <class Shifting, class Store, std::floating_point S>
void apply_shifting(const Shifting& shifting, Store& s, S dt) {
  constexpr int D = int(Store::Vector::RowsAtCompileTime);
  const std::size_t nb = s.nb;
  const std::ptrdiff_t n = std::ptrdiff_t(s.nf);
#pragma omp parallel for schedule(static)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    const std::size_t i = nb + std::size_t(k);
    ShiftSums<S, D> sums;
    S v2 = 0;
    for (std::size_t d = 0; d < std::size_t(D); ++d) {
      sums.grad_c[int(d)] = s.shift_sums[d][std::size_t(k)];
      v2 += s.v[d][i] * s.v[d][i];
    }
    sums.div_r = s.shift_sums[std::size_t(D)][std::size_t(k)];
    const Vec<S, D> dr = shifting.displacement(sums, std::sqrt(v2), dt);
    for (std::size_t d = 0; d < std::size_t(D); ++d) s.x[d][i] += dr[int(d)];
  }
}

/// True if every fluid particle of s is within limit2 (a distance^2) of where the last sort
/// put it; false also where a displacement is not finite.
template <class Store, std::floating_point S>
bool within_moves(const Store& s, S limit2) {
  return s.largest_move2() <= limit2;
}

/// True if every fluid position of s is finite (a sort needs them so).
template <class Store>
bool finite_positions(const Store& s) {
  constexpr int D = int(Store::Vector::RowsAtCompileTime);
  for (int d = 0; d < D; ++d) {
    for (std::size_t k = 0; k < s.nf; ++k) {
      if (!std::isfinite(s.x[std::size_t(d)][s.nb + k])) return false;
    }
  }
  return true;
}

}  // namespace sph::detail
