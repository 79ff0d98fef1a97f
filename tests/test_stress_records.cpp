/// detail::stage_stress, which the fluid pass uses to read its neighbours' SPS stress: with
/// AVX-512 (float, 3D) it loads 16 records at a time and transposes them in registers
/// (Avx512<float>::load_records_transposed); each staged value must be the record's own, exactly,
/// for every buffer length from 0 to past the capacity's vector remainder (full blocks of 16 and
/// the last partial one), with indices in any order and repeated. Where the build has no AVX-512
/// the fluid pass reads the records by index and this test checks the staging is not used.
#include <doctest/doctest.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <random>
#include <sph/solver/fluid_pair.hpp>
#include <vector>

namespace {

using sph::detail::NeighbourBuffer;
using sph::detail::StressRecord;

template <class S, int D>
void staged_loads_match_the_records() {
  constexpr int tau_size = sph::detail::symmetric_size<D>;
  if constexpr (!sph::detail::transposes_stress<S, D>) {
    CHECK(sizeof(StressRecord<S, D>) == tau_size * sizeof(S));
    MESSAGE("this build has no AVX-512: the fluid pass reads the stress records by index");
  } else {
    static_assert(sizeof(StressRecord<S, D>) == 32 && alignof(StressRecord<S, D>) == 32,
                  "a transposed 3D float stress record is 8 floats, aligned to its size");
    const std::size_t n_particles = 1000;
    std::vector<StressRecord<S, D>> records(n_particles);
    std::mt19937 rng(42);
    std::uniform_real_distribution<S> value(-1, 1);
    for (auto& r : records) {
      for (int q = 0; q < tau_size; ++q) r.c[q] = value(rng);
      // the padding must not leak into the staged rows
      r.c[6] = r.c[7] = 1e30f;
    }
    std::uniform_int_distribution<std::uint32_t> pick(0, std::uint32_t(n_particles - 1));
    auto buf = std::make_unique<NeighbourBuffer<S>>();
    std::vector<S> out(std::size_t(tau_size) * sph::detail::stress_stride<S> + 16);
    // 64-byte aligned rows, as the fluid pass's stack array has them
    S* rows = out.data();
    while (reinterpret_cast<std::uintptr_t>(rows) % 64 != 0) ++rows;
    for (int n : {0, 1, 7, 15, 16, 17, 31, 32, 33, 100, NeighbourBuffer<S>::capacity,
                  NeighbourBuffer<S>::capacity + 15}) {
      buf->n = n;
      for (int k = 0; k < n; ++k) buf->j[k] = k % 5 == 4 ? buf->j[k / 2] : pick(rng);
      const std::size_t i = pick(rng);
      sph::detail::stage_stress<tau_size>(records.data(), *buf, i, rows);
      int wrong = 0;
      for (int q = 0; q < tau_size; ++q) {
        for (int k = 0; k < n; ++k) {
          wrong += rows[std::size_t(q) * sph::detail::stress_stride<S> + std::size_t(k)] !=
                   records[buf->j[k]].c[q];
        }
      }
      INFO("buffer of " << n << " neighbours");
      CHECK(wrong == 0);
    }
  }
}

TEST_CASE("stress records: staged, transposed loads give each neighbour's own components") {
  staged_loads_match_the_records<float, 3>();
}

}  // namespace
