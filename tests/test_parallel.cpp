/// The loop helpers of core/parallel.hpp that the step's screens use, against the sequential
/// result on one and on two threads: detail::parallel_all_of (one failing index anywhere in
/// the range, and the empty range) and detail::parallel_max (random values, all negative, an
/// infinite one), and ParticleStore::largest_move2 against a loop over the particles.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <random>
#include <sph/core/parallel.hpp>
#include <sph/solver/particle_store.hpp>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {

/// Runs f on one thread and, where OpenMP has them, on two.
template <class F>
void on_one_and_two_threads(F&& f) {
#ifdef _OPENMP
  const int saved = omp_get_max_threads();
  for (int threads : {1, 2}) {
    omp_set_num_threads(threads);
    INFO("threads: " << threads);
    f();
  }
  omp_set_num_threads(saved);
#else
  f();
#endif
}

}  // namespace

TEST_CASE("parallel_all_of: false where exactly one index fails, wherever it is") {
  on_one_and_two_threads([] {
    const std::size_t n = 1000;
    CHECK(sph::detail::parallel_all_of({0, n}, [](std::size_t) { return true; }));
    CHECK(sph::detail::parallel_all_of({5, 5}, [](std::size_t) { return false; }));
    for (std::size_t bad :
         {std::size_t(0), std::size_t(1), std::size_t(499), std::size_t(998), std::size_t(999)}) {
      INFO("failing index: " << bad);
      CHECK_FALSE(sph::detail::parallel_all_of({0, n}, [&](std::size_t i) { return i != bad; }));
    }
    // the range's bounds: an index outside it is never asked
    CHECK(sph::detail::parallel_all_of({10, 20}, [](std::size_t i) { return i >= 10 && i < 20; }));
  });
}

TEST_CASE("parallel_max: the sequential maximum, 0 for an empty or all-negative range") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> values(1237);
  for (auto& v : values) v = u(rng);
  on_one_and_two_threads([&] {
    const float expected = std::max(0.0f, *std::max_element(values.begin(), values.end()));
    CHECK(sph::detail::parallel_max<float>({0, values.size()},
                                           [&](std::size_t i) { return values[i]; }) == expected);
    CHECK(sph::detail::parallel_max<float>({3, 3}, [](std::size_t) { return 1.0f; }) == 0.0f);
    // the largest value first, then last, in the range
    for (std::size_t top : {std::size_t(10), std::size_t(99)}) {
      INFO("largest at: " << top);
      CHECK(sph::detail::parallel_max<float>(
                {10, 100}, [&](std::size_t i) { return i == top ? 2.0f : 1.0f; }) == 2.0f);
    }
    CHECK(sph::detail::parallel_max<double>({0, 100},
                                            [](std::size_t i) { return -1.0 - double(i); }) == 0.0);
    std::vector<double> with_inf(500, 1.0);
    with_inf[321] = std::numeric_limits<double>::infinity();
    CHECK(std::isinf(sph::detail::parallel_max<double>(
        {0, with_inf.size()}, [&](std::size_t i) { return with_inf[i]; })));
  });
}

TEST_CASE("largest_move2: the largest squared displacement since the sort, +inf if not finite") {
  using Store = sph::detail::ParticleStore<float, 3, false, false, false>;
  Store s;
  s.nb = 3;
  s.nf = 400;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-0.01f, 0.01f);
  for (int d = 0; d < 3; ++d) {
    s.x[std::size_t(d)].assign(s.nb + s.nf, 0.5f);
    s.x_sorted[std::size_t(d)].assign(s.nf, 0.5f);
    for (std::size_t k = 0; k < s.nf; ++k) s.x[std::size_t(d)][s.nb + k] += u(rng);
  }
  // a boundary particle far from anything: not a fluid displacement, never counted
  s.x[0][0] = 100.0f;
  on_one_and_two_threads([&] {
    float expected = 0;
    for (std::size_t k = 0; k < s.nf; ++k) {
      float d2 = 0;
      for (std::size_t d = 0; d < 3; ++d) {
        const float dd = s.x[d][s.nb + k] - s.x_sorted[d][k];
        d2 += dd * dd;
      }
      expected = std::max(expected, d2);
    }
    CHECK(s.largest_move2() == doctest::Approx(expected).epsilon(1e-6));
    CHECK(s.largest_move2() < 3 * 0.01f * 0.01f * 1.0001f);
  });
  s.x[1][s.nb + 250] = std::numeric_limits<float>::quiet_NaN();
  on_one_and_two_threads([&] { CHECK(std::isinf(s.largest_move2())); });
}
