#pragma once
/// \file
/// The Hilbert curve over a 2D or 3D grid of 2^bits cells per axis: the position of a cell along
/// the curve. Consecutive positions are face neighbours, so that a contiguous piece of the curve
/// is a compact region with a small surface, which is what a domain decomposition wants (Warren &
/// Salmon 1993 use the curve for particle codes; SPH-EXA's Cornerstone domain does too).
///
/// The index follows Skilling's transposed form (J. Skilling, "Programming the Hilbert curve",
/// AIP Conf. Proc. 707, 381, 2004): the coordinates are turned, level by level from the coarsest,
/// into the curve's Gray-coded digits, one bit per axis per level, and the digits are then read
/// from the coarsest level down, axis 0 first.
#include <array>
#include <cstdint>
#include <sph/core/error.hpp>

namespace sph::distributed {

/// Largest number of bits per axis hilbert_index accepts in D dimensions (the index is 64 bits).
template <int D>
inline constexpr int hilbert_max_bits = 64 / D;

/// Position along the Hilbert curve of the cell with integer coordinates c (each in
/// [0, 2^bits)) of a D-dimensional grid of 2^bits cells per axis: a bijection onto
/// [0, 2^(D bits)) in which consecutive values belong to face-adjacent cells.
template <int D>
std::uint64_t hilbert_index(std::array<std::uint32_t, D> c, int bits) {
  static_assert(D >= 2 && D <= 3, "the Hilbert curve is provided for 2D and 3D grids");
  require_in_range("Hilbert curve bits per axis", bits, 1, hilbert_max_bits<D>);
  const std::uint32_t top = std::uint32_t(1) << (bits - 1);
  // Undo the rotations and reflections of the finer levels, from the coarsest bit down: where
  // axis i's bit is set the lower bits of axis 0 are reflected, otherwise axes 0 and i swap them.
  for (std::uint32_t q = top; q > 1; q >>= 1) {
    const std::uint32_t lower = q - 1;
    for (int i = 0; i < D; ++i) {
      if (c[std::size_t(i)] & q) {
        c[0] ^= lower;
      } else {
        const std::uint32_t swap = (c[0] ^ c[std::size_t(i)]) & lower;
        c[0] ^= swap;
        c[std::size_t(i)] ^= swap;
      }
    }
  }
  // Gray code across the axes, then the correction that makes the curve continuous.
  for (int i = 1; i < D; ++i) c[std::size_t(i)] ^= c[std::size_t(i - 1)];
  std::uint32_t flip = 0;
  for (std::uint32_t q = top; q > 1; q >>= 1) {
    if (c[std::size_t(D - 1)] & q) flip ^= q - 1;
  }
  for (auto& x : c) x ^= flip;
  std::uint64_t index = 0;
  for (int b = bits - 1; b >= 0; --b) {
    for (int i = 0; i < D; ++i) index = (index << 1) | ((c[std::size_t(i)] >> b) & 1u);
  }
  return index;
}

/// Bits per axis for a grid whose largest axis has `cells` cells: the smallest b with
/// 2^b >= cells (at least 1).
inline int hilbert_bits_for(int cells) {
  int bits = 1;
  while ((std::int64_t(1) << bits) < std::int64_t(cells)) ++bits;
  return bits;
}

}  // namespace sph::distributed
