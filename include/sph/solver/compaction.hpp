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
#include <type_traits>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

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
#if defined(__AVX512F__)
  if constexpr (std::is_same_v<S, float>) {
    const __m512 vx = _mm512_set1_ps(xi), vy = _mm512_set1_ps(yi), vz = _mm512_set1_ps(zi);
    const __m512 vr2 = _mm512_set1_ps(r2max);
    for (; k < ke && n < buf.capacity; k += 16) {
      const std::size_t left = ke - k;
      const __mmask16 valid = left >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << left) - 1);
      const __m512 rx = _mm512_sub_ps(vx, _mm512_maskz_loadu_ps(valid, sx + k));
      const __m512 ry = _mm512_sub_ps(vy, _mm512_maskz_loadu_ps(valid, sy + k));
      __m512 r2 = _mm512_fmadd_ps(ry, ry, _mm512_mul_ps(rx, rx));
      __m512 rz = _mm512_setzero_ps();
      if constexpr (D == 3) {
        rz = _mm512_sub_ps(vz, _mm512_maskz_loadu_ps(valid, sz + k));
        r2 = _mm512_fmadd_ps(rz, rz, r2);
      }
      const __mmask16 hit = _mm512_mask_cmp_ps_mask(valid, r2, vr2, _CMP_LT_OQ);
      _mm512_storeu_ps(buf.rx + n, _mm512_maskz_compress_ps(hit, rx));
      _mm512_storeu_ps(buf.ry + n, _mm512_maskz_compress_ps(hit, ry));
      _mm512_storeu_ps(buf.rz + n, _mm512_maskz_compress_ps(hit, rz));
      const __m512i idx = _mm512_maskz_loadu_epi32(valid, sj + k);
      _mm512_storeu_si512(buf.j + n, _mm512_maskz_compress_epi32(hit, idx));
      n += __builtin_popcount(unsigned(hit));
    }
    buf.n = n;
    return k < ke ? k : ke;
  }
#endif
#if defined(__AVX512F__) && defined(__AVX512VL__)
  // The same for double, 8 lanes (the indices are compressed as 8 32-bit lanes): without it
  // double runs the scalar loop below, at half the rate (docs/performance.md, 1.9x measured).
  if constexpr (std::is_same_v<S, double>) {
    const __m512d vx = _mm512_set1_pd(xi), vy = _mm512_set1_pd(yi), vz = _mm512_set1_pd(zi);
    const __m512d vr2 = _mm512_set1_pd(r2max);
    for (; k < ke && n < buf.capacity; k += 8) {
      const std::size_t left = ke - k;
      const __mmask8 valid = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1);
      const __m512d rx = _mm512_sub_pd(vx, _mm512_maskz_loadu_pd(valid, sx + k));
      const __m512d ry = _mm512_sub_pd(vy, _mm512_maskz_loadu_pd(valid, sy + k));
      __m512d r2 = _mm512_fmadd_pd(ry, ry, _mm512_mul_pd(rx, rx));
      __m512d rz = _mm512_setzero_pd();
      if constexpr (D == 3) {
        rz = _mm512_sub_pd(vz, _mm512_maskz_loadu_pd(valid, sz + k));
        r2 = _mm512_fmadd_pd(rz, rz, r2);
      }
      const __mmask8 hit = _mm512_mask_cmp_pd_mask(valid, r2, vr2, _CMP_LT_OQ);
      _mm512_storeu_pd(buf.rx + n, _mm512_maskz_compress_pd(hit, rx));
      _mm512_storeu_pd(buf.ry + n, _mm512_maskz_compress_pd(hit, ry));
      _mm512_storeu_pd(buf.rz + n, _mm512_maskz_compress_pd(hit, rz));
      const __m256i idx = _mm256_maskz_loadu_epi32(valid, sj + k);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(buf.j + n),
                          _mm256_maskz_compress_epi32(hit, idx));
      n += __builtin_popcount(unsigned(hit));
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
