#pragma once
/// \file
/// Neighbour compaction, the first half of the two-phase pair loop: candidates are tested
/// against the interaction radius, and those inside are packed (index and r_ij) into a small
/// per-thread buffer that the physics loop then sweeps with every vector lane doing useful
/// work. With a cell edge of R + skin only about one candidate in seven is a neighbour, so
/// testing cheaply and computing only on hits is what pays. The candidates are a cell's packed
/// candidate list (cell_candidates.hpp): positions and indices.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sph/solver/avx512.hpp>
#include <type_traits>

namespace sph::detail {

/// |r|^2 of a packed pair, the same sum (the same FMA order) as the AVX-512 compaction's, so
/// that the pair loops recompute the value the candidate test used, bit for bit: one FMA costs
/// less than storing and reloading it.
template <int D, class S>
inline __attribute__((always_inline)) S squared_distance(S rx, S ry, [[maybe_unused]] S rz) {
#if defined(__FMA__)
  const S r2 = std::fma(ry, ry, rx * rx);
  if constexpr (D == 3) return std::fma(rz, rz, r2);
  return r2;
#else
  const S r2 = ry * ry + rx * rx;
  if constexpr (D == 3) return rz * rz + r2;
  return r2;
#endif
}

/// Packed neighbours of one particle in one group (fluid or boundary): index and r_ij
/// (r_z = 0 in 2D); |r_ij|^2 is squared_distance<D>(rx, ry, rz).
template <class S, int Capacity = 512>
struct NeighbourBuffer {
  static constexpr int capacity = Capacity;
  /// Room kept free so that one vector of candidates can always be appended.
  static constexpr int slack = 16;
  alignas(64) std::uint32_t j[Capacity + slack];
  alignas(64) S rx[Capacity + slack];
  alignas(64) S ry[Capacity + slack];
  alignas(64) S rz[Capacity + slack];
  int n = 0;
  bool full() const { return n >= Capacity; }
};

/// Appends to buf every candidate k in [kb, ke) of the arrays (sx, sy, sz, sj) with
/// |x_i - x_k|^2 < r2max, as index sj[k] and r_ik; stops early (returning the first k not
/// examined) when the buffer is full, so the caller can flush and resume.
template <class S, int D, int C>
inline __attribute__((always_inline)) std::size_t compact(S xi, S yi, S zi, const S* sx,
                                                          const S* sy, const S* sz,
                                                          const std::uint32_t* sj, std::size_t kb,
                                                          std::size_t ke, S r2max,
                                                          NeighbourBuffer<S, C>& buf) {
  std::size_t k = kb;
  // (n in a register: the stores through __m512i may alias buf.n)
  int n = buf.n;
#if defined(SPH_AVX512)
  if constexpr (std::is_same_v<S, float> || std::is_same_v<S, double>) {
    using A = Avx512<S>;
    const auto vx = A::set1(xi), vy = A::set1(yi), vz = A::set1(zi), vr2 = A::set1(r2max);
    for (; k < ke && n < buf.capacity; k += A::lanes) {
      const auto valid = A::first(ke - k);
      const auto rx = A::sub(vx, A::load(valid, sx + k));
      const auto ry = A::sub(vy, A::load(valid, sy + k));
      auto r2 = A::fmadd(ry, ry, A::mul(rx, rx));
      auto rz = A::zero();
      if constexpr (D == 3) {
        rz = A::sub(vz, A::load(valid, sz + k));
        r2 = A::fmadd(rz, rz, r2);
      }
      const auto hit = A::less(valid, r2, vr2);
      A::store_packed(buf.rx + n, hit, rx);
      A::store_packed(buf.ry + n, hit, ry);
      A::store_packed(buf.rz + n, hit, rz);
      A::store_packed(buf.j + n, hit, A::load_index(valid, sj + k));
      n += A::count(hit);
    }
    buf.n = n;
    return k < ke ? k : ke;
  }
#endif
  for (; k < ke && n < buf.capacity; ++k) {
    const S rx = xi - sx[k], ry = yi - sy[k];
    const S rz = D == 3 ? zi - sz[k] : S(0);
    const S r2 = squared_distance<D>(rx, ry, rz);
    buf.j[n] = sj[k];
    buf.rx[n] = rx;
    buf.ry[n] = ry;
    buf.rz[n] = rz;
    n += r2 < r2max ? 1 : 0;
  }
  buf.n = n;
  return k;
}

}  // namespace sph::detail
