/// detail::compact_within, the first phase of every pair loop, against a brute-force selection:
/// float and double (each with its AVX-512 path where the build has one, else the scalar loop),
/// 2D and 3D, runs of every length from 0 to 40 (the vector remainder), and a small buffer that
/// fills up, so that the flush-and-resume protocol is exercised.
#include <doctest/doctest.h>

#include <cmath>
#include <cstddef>
#include <random>
#include <sph/solver/compaction.hpp>
#include <vector>

namespace {

template <class S, int D>
void compaction_matches_brute_force() {
  constexpr int capacity = 32;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  const S r2max = S(0.5);
  std::vector<S> x(200), y(200), z(200);
  for (std::size_t k = 0; k < x.size(); ++k) {
    // keep every |r|^2 away from r2max by more than rounding, so that the FMA order of the
    // vector path cannot move a candidate across the radius
    do {
      x[k] = S(u(rng));
      y[k] = S(u(rng));
      z[k] = D == 3 ? S(u(rng)) : S(0);
    } while (std::abs(double(x[k]) * x[k] + double(y[k]) * y[k] + double(z[k]) * z[k] -
                      double(r2max)) < 1e-4);
  }
  long checked = 0;
  for (std::size_t jb = 0; jb < 60; jb += 7) {
    for (std::size_t len = 0; len <= 40; ++len) {
      const std::size_t je = jb + len;
      std::vector<std::size_t> expected;
      for (std::size_t j = jb; j < je; ++j) {
        const S rx = -x[j], ry = -y[j], rz = D == 3 ? -z[j] : S(0);
        if (rx * rx + ry * ry + rz * rz < r2max) expected.push_back(j);
      }
      sph::detail::NeighbourBuffer<S, capacity> buf;
      std::vector<std::size_t> found;
      auto flush = [&] {
        for (int k = 0; k < buf.n; ++k) {
          const std::size_t j = buf.j[k];
          REQUIRE(j >= jb);
          REQUIRE(j < je);
          CHECK(buf.rx[k] == -x[j]);
          CHECK(buf.ry[k] == -y[j]);
          CHECK(buf.rz[k] == (D == 3 ? -z[j] : S(0)));
          const double r2 = double(x[j]) * x[j] + double(y[j]) * y[j] + double(z[j]) * z[j];
          CHECK(double(sph::detail::squared_distance<D>(buf.rx[k], buf.ry[k], buf.rz[k])) ==
                doctest::Approx(r2).epsilon(1e-6));
          found.push_back(j);
        }
        buf.n = 0;
      };
      for (std::size_t j = jb; j < je;) {
        j = sph::detail::compact_within<S, D>(S(0), S(0), S(0), x.data(), y.data(), z.data(), j, je,
                                              r2max, buf);
        if (buf.full()) flush();
      }
      flush();
      CHECK(found == expected);
      checked += long(expected.size());
    }
  }
  CHECK(checked > 1000);  // the radius keeps a fair share of the candidates
}

}  // namespace

TEST_CASE("compaction: packed neighbours match a brute-force selection") {
  SUBCASE("float 2D") { compaction_matches_brute_force<float, 2>(); }
  SUBCASE("float 3D") { compaction_matches_brute_force<float, 3>(); }
  SUBCASE("double 2D") { compaction_matches_brute_force<double, 2>(); }
  SUBCASE("double 3D") { compaction_matches_brute_force<double, 3>(); }
}
