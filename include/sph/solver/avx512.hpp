#pragma once
/// \file
/// The AVX-512 operations the candidate loops use (compaction.hpp, cell_candidates.hpp), for
/// float (16 lanes) and double (8 lanes) behind one interface, so that each loop is written
/// once: masked loads, arithmetic, a compare into a lane mask, and the packing of the lanes a
/// mask selects (vcompress) with their 32-bit indices. SPH_AVX512 is defined where the build
/// targets AVX-512 F and VL; elsewhere the loops run their scalar form.
#include <cstddef>
#include <cstdint>

#if defined(__AVX512F__) && defined(__AVX512VL__)
#define SPH_AVX512 1
#include <immintrin.h>

namespace sph::detail {

template <class S>
struct Avx512;

/// 16 float lanes; indices in one __m512i.
template <>
struct Avx512<float> {
  using Vec = __m512;
  using Mask = __mmask16;
  using Index = __m512i;
  static constexpr int lanes = 16;
  /// The first min(left, 16) lanes.
  static Mask first(std::size_t left) { return left >= 16 ? Mask(0xFFFF) : Mask((1u << left) - 1); }
  static Vec set1(float x) { return _mm512_set1_ps(x); }
  static Vec zero() { return _mm512_setzero_ps(); }
  static Vec load(Mask m, const float* p) { return _mm512_maskz_loadu_ps(m, p); }
  static Vec add(Vec a, Vec b) { return _mm512_add_ps(a, b); }
  static Vec sub(Vec a, Vec b) { return _mm512_sub_ps(a, b); }
  static Vec mul(Vec a, Vec b) { return _mm512_mul_ps(a, b); }
  /// a b + c, one rounding.
  static Vec fmadd(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
  /// (maskz_max with every lane set: GCC 12's _mm512_max_ps trips -Wmaybe-uninitialized)
  static Vec max(Vec a, Vec b) { return _mm512_maskz_max_ps(Mask(0xFFFF), a, b); }
  /// The lanes of m where a < b.
  static Mask less(Mask m, Vec a, Vec b) { return _mm512_mask_cmp_ps_mask(m, a, b, _CMP_LT_OQ); }
  /// Stores the lanes of v that m selects, packed, at p (writes a whole vector).
  static void store_packed(float* p, Mask m, Vec v) {
    _mm512_storeu_ps(p, _mm512_maskz_compress_ps(m, v));
  }
  static Index load_index(Mask m, const std::uint32_t* p) { return _mm512_maskz_loadu_epi32(m, p); }
  /// j, j + 1, ..., j + 15.
  static Index iota(std::size_t j) {
    return _mm512_add_epi32(
        _mm512_set1_epi32(int(j)),
        _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15));
  }
  static void store_packed(std::uint32_t* p, Mask m, Index i) {
    _mm512_storeu_si512(p, _mm512_maskz_compress_epi32(m, i));
  }
  static int count(Mask m) { return __builtin_popcount(unsigned(m)); }

  /// Loads the 8-float records at records + 8 j[k] for the 16 indices j[0..15] and stores their
  /// first Rows elements transposed: out[d * stride + k] = element d of record j[k]. Two records
  /// per register, then per 256-bit half the 8 x 8 transpose (unpack, shuffle, and one lane
  /// permute per row): 16 loads and about 3 instructions per row instead of 16 scalar loads
  /// and inserts. out and stride must keep each row 64-byte aligned.
  template <int Rows>
  static void load_records_transposed(const float* records, const std::uint32_t* j, float* out,
                                      std::size_t stride) {
    static_assert(Rows >= 1 && Rows <= 8, "a record holds 8 floats");
    __m512 z[8];
    for (int k = 0; k < 8; ++k) {
      const __m256 lo = _mm256_loadu_ps(records + 8 * std::size_t(j[k]));
      const __m256 hi = _mm256_loadu_ps(records + 8 * std::size_t(j[k + 8]));
      z[k] = _mm512_castpd_ps(_mm512_maskz_insertf64x4(
          __mmask8(0xFF), _mm512_castps_pd(_mm512_castps256_ps512(lo)), _mm256_castps_pd(hi), 1));
    }
    // per 128-bit lane: records 2k and 2k + 1 interleaved, then elements e (e + 4) of records
    // 4h .. 4h + 3 in u[4h + e] (maskz forms with every lane set, as in max above)
    __m512 t[8], u[8];
    for (int k = 0; k < 4; ++k) {
      t[2 * k] = _mm512_maskz_unpacklo_ps(Mask(0xFFFF), z[2 * k], z[2 * k + 1]);
      t[2 * k + 1] = _mm512_maskz_unpackhi_ps(Mask(0xFFFF), z[2 * k], z[2 * k + 1]);
    }
    for (int h = 0; h < 2; ++h) {
      u[4 * h] = _mm512_shuffle_ps(t[4 * h], t[4 * h + 2], 0x44);
      u[4 * h + 1] = _mm512_shuffle_ps(t[4 * h], t[4 * h + 2], 0xEE);
      u[4 * h + 2] = _mm512_shuffle_ps(t[4 * h + 1], t[4 * h + 3], 0x44);
      u[4 * h + 3] = _mm512_shuffle_ps(t[4 * h + 1], t[4 * h + 3], 0xEE);
    }
    // element d < 4: 128-bit lanes 0 and 2 of u[d] and u[d + 4]; d >= 4: lanes 1 and 3
    const __m512i low = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
    const __m512i high =
        _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
    for (int d = 0; d < Rows; ++d) {
      const __m512 row = d < 4 ? _mm512_permutex2var_ps(u[d], low, u[d + 4])
                               : _mm512_permutex2var_ps(u[d - 4], high, u[d]);
      _mm512_store_ps(out + std::size_t(d) * stride, row);
    }
  }
};

/// 8 double lanes; indices as 8 32-bit lanes of a __m256i.
template <>
struct Avx512<double> {
  using Vec = __m512d;
  using Mask = __mmask8;
  using Index = __m256i;
  static constexpr int lanes = 8;
  static Mask first(std::size_t left) { return left >= 8 ? Mask(0xFF) : Mask((1u << left) - 1); }
  static Vec set1(double x) { return _mm512_set1_pd(x); }
  static Vec zero() { return _mm512_setzero_pd(); }
  static Vec load(Mask m, const double* p) { return _mm512_maskz_loadu_pd(m, p); }
  static Vec add(Vec a, Vec b) { return _mm512_add_pd(a, b); }
  static Vec sub(Vec a, Vec b) { return _mm512_sub_pd(a, b); }
  static Vec mul(Vec a, Vec b) { return _mm512_mul_pd(a, b); }
  static Vec fmadd(Vec a, Vec b, Vec c) { return _mm512_fmadd_pd(a, b, c); }
  static Vec max(Vec a, Vec b) { return _mm512_maskz_max_pd(Mask(0xFF), a, b); }
  static Mask less(Mask m, Vec a, Vec b) { return _mm512_mask_cmp_pd_mask(m, a, b, _CMP_LT_OQ); }
  static void store_packed(double* p, Mask m, Vec v) {
    _mm512_storeu_pd(p, _mm512_maskz_compress_pd(m, v));
  }
  static Index load_index(Mask m, const std::uint32_t* p) { return _mm256_maskz_loadu_epi32(m, p); }
  static Index iota(std::size_t j) {
    return _mm256_add_epi32(_mm256_set1_epi32(int(j)), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
  }
  static void store_packed(std::uint32_t* p, Mask m, Index i) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm256_maskz_compress_epi32(m, i));
  }
  static int count(Mask m) { return __builtin_popcount(unsigned(m)); }
};

}  // namespace sph::detail
#endif
