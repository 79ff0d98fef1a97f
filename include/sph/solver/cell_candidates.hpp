#pragma once
/// \file
/// The candidates of one cell's particles, gathered once per cell: the particles of the
/// cell's neighbour runs that lie within R of the bounding box of the cell's own particles,
/// packed into one contiguous list per buffer (fluid and mirror ghosts; boundary). Every
/// particle of the cell then tests one list instead of its 9 runs (3 in 2D) per group:
/// about 0.69 of the candidates of the 27-cell stencil in 3D (the Minkowski sum of a cell and
/// a ball of radius R against the stencil's cube), in one loop whose remainder is paid once,
/// not once per run. The lists keep the order of the runs, so the neighbours each particle
/// packs, and the order of its sums, are those of the runs themselves.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sph/core/types.hpp>
#include <sph/solver/compaction.hpp>
#include <type_traits>
#include <vector>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace sph::detail {

/// Packed candidates: image positions (x_j plus the periodic shift of its run) and indices.
template <std::floating_point S>
struct CandidateList {
  /// Room kept past n, so that one vector of candidates can always be stored.
  static constexpr std::size_t slack = 16;
  std::vector<S> x, y, z;
  std::vector<std::uint32_t> j;
  std::size_t n = 0;

  /// Makes room for `more` candidates past n.
  void reserve_more(std::size_t more) {
    const std::size_t need = n + more + slack;
    if (need <= j.size()) return;
    const std::size_t size = std::max(need, 2 * j.size());
    x.resize(size);
    y.resize(size);
    z.resize(size);
    j.resize(size);
  }
};

/// The bounding box of a cell's particles, [lo, hi] per axis (axis 2 unused in 2D), and the
/// squared reach of their candidates.
template <std::floating_point S>
struct CellBox {
  std::array<S, 3> lo{}, hi{};
  S reach2 = 0;
};

/// Sets box.reach2 to (R + margin)^2 for the box's lo and hi (axes [0, D)), the margin (16
/// units in the last place of the largest coordinate) being more than the rounding of any pair
/// distance computed near the box: a candidate the box test drops is never within R of a point
/// of the box, as computed by the pair test.
template <int D, std::floating_point S>
void set_reach(CellBox<S>& box, S R) {
  S extent = R;
  for (int d = 0; d < D; ++d) {
    extent = std::max({extent, std::abs(box.lo[std::size_t(d)]), std::abs(box.hi[std::size_t(d)])});
  }
  const S reach = R + 16 * std::numeric_limits<S>::epsilon() * extent;
  box.reach2 = reach * reach;
}

/// The box of the particles [ib, ie) of s (a non-empty range) at their current positions,
/// with the reach of set_reach.
template <class Store, std::floating_point S>
CellBox<S> cell_box(const Store& s, std::size_t ib, std::size_t ie, S R) {
  constexpr int D = int(Store::Vector::RowsAtCompileTime);
  CellBox<S> box;
  for (int d = 0; d < D; ++d) {
    const S* x = s.x[std::size_t(d)].data();
    const auto [lo, hi] = std::minmax_element(x + ib, x + ie);
    box.lo[std::size_t(d)] = *lo;
    box.hi[std::size_t(d)] = *hi;
  }
  set_reach<D>(box, R);
  return box;
}

/// Appends to list every particle j in [jb, je) of the arrays (sx, sy, sz) whose image
/// x_j + shift lies within reach of box (squared distance to it below box.reach2), with
/// index j.
template <std::floating_point S, int D>
void append_near_box(const CellBox<S>& box, const Vec<S, D>& shift, const S* sx, const S* sy,
                     const S* sz, std::size_t jb, std::size_t je, CandidateList<S>& list) {
  const S reach2 = box.reach2;
  if (je <= jb) return;
  list.reserve_more(je - jb);
  const bool shifted = !shift.isZero();
  const S s0 = shift[0], s1 = shift[1], s2 = D == 3 ? shift[D - 1] : S(0);
  std::size_t n = list.n, j = jb;
#if defined(__AVX512F__)
  if constexpr (std::is_same_v<S, float>) {
    const __m512 lo0 = _mm512_set1_ps(box.lo[0]), hi0 = _mm512_set1_ps(box.hi[0]);
    const __m512 lo1 = _mm512_set1_ps(box.lo[1]), hi1 = _mm512_set1_ps(box.hi[1]);
    const __m512 lo2 = _mm512_set1_ps(box.lo[2]), hi2 = _mm512_set1_ps(box.hi[2]);
    const __m512 v0 = _mm512_set1_ps(s0), v1 = _mm512_set1_ps(s1), v2 = _mm512_set1_ps(s2);
    const __m512 zero = _mm512_setzero_ps(), vr2 = _mm512_set1_ps(reach2);
    const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
    // (maskz_max with every lane set: GCC 12's _mm512_max_ps trips -Wmaybe-uninitialized)
    const __mmask16 all = 0xFFFF;
    auto gap = [&](__m512 p, __m512 lo, __m512 hi) {
      return _mm512_maskz_max_ps(
          all, _mm512_maskz_max_ps(all, _mm512_sub_ps(lo, p), _mm512_sub_ps(p, hi)), zero);
    };
    for (; j < je; j += 16) {
      const std::size_t left = je - j;
      const __mmask16 valid = left >= 16 ? __mmask16(0xFFFF) : __mmask16((1u << left) - 1);
      __m512 px = _mm512_maskz_loadu_ps(valid, sx + j);
      __m512 py = _mm512_maskz_loadu_ps(valid, sy + j);
      __m512 pz = D == 3 ? _mm512_maskz_loadu_ps(valid, sz + j) : zero;
      if (shifted) {
        px = _mm512_add_ps(px, v0);
        py = _mm512_add_ps(py, v1);
        if constexpr (D == 3) pz = _mm512_add_ps(pz, v2);
      }
      const __m512 gx = gap(px, lo0, hi0), gy = gap(py, lo1, hi1);
      __m512 d2 = _mm512_fmadd_ps(gy, gy, _mm512_mul_ps(gx, gx));
      if constexpr (D == 3) {
        const __m512 gz = gap(pz, lo2, hi2);
        d2 = _mm512_fmadd_ps(gz, gz, d2);
      }
      const __mmask16 keep = _mm512_mask_cmp_ps_mask(valid, d2, vr2, _CMP_LT_OQ);
      _mm512_storeu_ps(list.x.data() + n, _mm512_maskz_compress_ps(keep, px));
      _mm512_storeu_ps(list.y.data() + n, _mm512_maskz_compress_ps(keep, py));
      if constexpr (D == 3) _mm512_storeu_ps(list.z.data() + n, _mm512_maskz_compress_ps(keep, pz));
      const __m512i idx = _mm512_add_epi32(_mm512_set1_epi32(int(j)), lane);
      _mm512_storeu_si512(list.j.data() + n, _mm512_maskz_compress_epi32(keep, idx));
      n += std::size_t(__builtin_popcount(unsigned(keep)));
    }
    list.n = n;
    return;
  }
#endif
#if defined(__AVX512F__) && defined(__AVX512VL__)
  // the same for double, 8 lanes (indices as 8 32-bit lanes)
  if constexpr (std::is_same_v<S, double>) {
    const __m512d lo0 = _mm512_set1_pd(box.lo[0]), hi0 = _mm512_set1_pd(box.hi[0]);
    const __m512d lo1 = _mm512_set1_pd(box.lo[1]), hi1 = _mm512_set1_pd(box.hi[1]);
    const __m512d lo2 = _mm512_set1_pd(box.lo[2]), hi2 = _mm512_set1_pd(box.hi[2]);
    const __m512d v0 = _mm512_set1_pd(s0), v1 = _mm512_set1_pd(s1), v2 = _mm512_set1_pd(s2);
    const __m512d zero = _mm512_setzero_pd(), vr2 = _mm512_set1_pd(reach2);
    const __m256i lane = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
    const __mmask8 all = 0xFF;
    auto gap = [&](__m512d p, __m512d lo, __m512d hi) {
      return _mm512_maskz_max_pd(
          all, _mm512_maskz_max_pd(all, _mm512_sub_pd(lo, p), _mm512_sub_pd(p, hi)), zero);
    };
    for (; j < je; j += 8) {
      const std::size_t left = je - j;
      const __mmask8 valid = left >= 8 ? __mmask8(0xFF) : __mmask8((1u << left) - 1);
      __m512d px = _mm512_maskz_loadu_pd(valid, sx + j);
      __m512d py = _mm512_maskz_loadu_pd(valid, sy + j);
      __m512d pz = D == 3 ? _mm512_maskz_loadu_pd(valid, sz + j) : zero;
      if (shifted) {
        px = _mm512_add_pd(px, v0);
        py = _mm512_add_pd(py, v1);
        if constexpr (D == 3) pz = _mm512_add_pd(pz, v2);
      }
      const __m512d gx = gap(px, lo0, hi0), gy = gap(py, lo1, hi1);
      __m512d d2 = _mm512_fmadd_pd(gy, gy, _mm512_mul_pd(gx, gx));
      if constexpr (D == 3) {
        const __m512d gz = gap(pz, lo2, hi2);
        d2 = _mm512_fmadd_pd(gz, gz, d2);
      }
      const __mmask8 keep = _mm512_mask_cmp_pd_mask(valid, d2, vr2, _CMP_LT_OQ);
      _mm512_storeu_pd(list.x.data() + n, _mm512_maskz_compress_pd(keep, px));
      _mm512_storeu_pd(list.y.data() + n, _mm512_maskz_compress_pd(keep, py));
      if constexpr (D == 3) _mm512_storeu_pd(list.z.data() + n, _mm512_maskz_compress_pd(keep, pz));
      const __m256i idx = _mm256_add_epi32(_mm256_set1_epi32(int(j)), lane);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(list.j.data() + n),
                          _mm256_maskz_compress_epi32(keep, idx));
      n += std::size_t(__builtin_popcount(unsigned(keep)));
    }
    list.n = n;
    return;
  }
#endif
  for (; j < je; ++j) {
    const S p[3] = {shifted ? sx[j] + s0 : sx[j], shifted ? sy[j] + s1 : sy[j],
                    D == 3 ? (shifted ? sz[j] + s2 : sz[j]) : S(0)};
    S d2 = 0;
    for (int d = 0; d < D; ++d) {
      const S g =
          std::max(std::max(box.lo[std::size_t(d)] - p[d], p[d] - box.hi[std::size_t(d)]), S(0));
      d2 += g * g;
    }
    list.x[n] = p[0];
    list.y[n] = p[1];
    list.z[n] = p[2];
    list.j[n] = std::uint32_t(j);
    n += d2 < reach2 ? 1 : 0;
  }
  list.n = n;
}

/// Appends to buf every candidate of list within R of (xi, yi, zi) (r2max = R^2), calling
/// flush() whenever buf is full; flush must empty it.
template <std::floating_point S, int D, class Flush>
inline __attribute__((always_inline)) void gather_listed(S xi, S yi, S zi,
                                                         const CandidateList<S>& list, S r2max,
                                                         NeighbourBuffer<S>& buf, Flush&& flush) {
  for (std::size_t k = 0; k < list.n;) {
    k = compact<S, D>(xi, yi, zi, list.x.data(), list.y.data(), list.z.data(), list.j.data(), k,
                      list.n, r2max, buf);
    if (buf.full()) flush();
  }
}

}  // namespace sph::detail
