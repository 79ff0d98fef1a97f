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
