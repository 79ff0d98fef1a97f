/// detail::compact, the first phase of every pair loop, against a brute-force selection:
/// float and double (each with its AVX-512 path where the build has one, else the scalar loop),
/// 2D and 3D, runs of every length from 0 to 40 (the vector remainder), and a small buffer that
/// fills up, so that the flush-and-resume protocol is exercised.
#include <doctest/doctest.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <sph/solver/cell_candidates.hpp>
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
  // the index of candidate k is sj[k] (a list's particle index), not k itself
  std::vector<std::uint32_t> sj(x.size());
  for (std::size_t k = 0; k < sj.size(); ++k) sj[k] = std::uint32_t(1000 + 3 * k);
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
          REQUIRE(buf.j[k] >= 1000);
          REQUIRE((buf.j[k] - 1000) % 3 == 0);
          const std::size_t j = (buf.j[k] - 1000) / 3;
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
        j = sph::detail::compact<S, D>(S(0), S(0), S(0), x.data(), y.data(), z.data(), sj.data(), j,
                                       je, r2max, buf);
        if (buf.full()) flush();
      }
      flush();
      CHECK(found == expected);
      checked += long(expected.size());
    }
  }
  CHECK(checked > 1000);  // the radius keeps a fair share of the candidates
}

/// The positions of a particle store, all cell_box reads.
template <class S, int D>
struct PositionStore {
  using Vector = sph::Vec<S, D>;
  std::array<std::vector<S>, D> x;
};

/// The candidate list of a cell (cell_candidates.hpp) against a brute-force search: a box of
/// "own" particles, three runs of candidates (one with a periodic shift), and for each own
/// particle the neighbours packed from the list are exactly the candidates within R of it,
/// in the order of the runs.
template <class S, int D>
void cell_candidates_match_brute_force(bool shifted) {
  using V = sph::Vec<S, D>;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 1);
  const S R = S(0.1);
  // own particles in [0.3, 0.4]^D, candidates in [0.15, 0.55]^D: some far from the box
  struct Cloud {
    std::vector<S> x[3];
  } cloud;
  const std::size_t own = 20, runs[4] = {20, 90, 160, 260};
  for (std::size_t k = 0; k < runs[3]; ++k) {
    const double lo = k < own ? 0.3 : 0.15, width = k < own ? 0.1 : 0.4;
    for (int d = 0; d < 3; ++d) cloud.x[d].push_back(d < D ? S(lo + width * u(rng)) : S(0));
  }
  // the third run is the periodic image: its particles lie one period (1.0 along axis 0) away
  V shift = V::Zero();
  if (shifted) {
    shift[0] = S(1);
    for (std::size_t k = runs[2]; k < runs[3]; ++k) cloud.x[0][k] -= S(1);
  }
  PositionStore<S, D> store;
  for (int d = 0; d < D; ++d) store.x[std::size_t(d)] = cloud.x[d];
  const auto box = sph::detail::cell_box(store, 0, own, R);
  sph::detail::CandidateList<S> list;
  const S* sz = store.x[std::size_t(D - 1)].data();
  for (int r = 0; r < 3; ++r) {
    sph::detail::append_near_box<S, D>(box, r == 2 ? shift : V::Zero(), store.x[0].data(),
                                       store.x[1].data(), sz, runs[r], runs[r + 1], list);
  }
  CHECK(list.n < runs[3] - runs[0]);  // the box test drops the far candidates
  const S r2max = R * R;
  long found_total = 0;
  for (std::size_t i = 0; i < own; ++i) {
    const S xi = store.x[0][i], yi = store.x[1][i], zi = D == 3 ? sz[i] : S(0);
    std::vector<std::size_t> expected, found;
    for (int r = 0; r < 3; ++r) {
      for (std::size_t j = runs[r]; j < runs[r + 1]; ++j) {
        const S sh = r == 2 ? shift[0] : S(0);
        const S rx = xi - (store.x[0][j] + sh), ry = yi - store.x[1][j];
        const S rz = D == 3 ? zi - sz[j] : S(0);
        if (sph::detail::squared_distance<D>(rx, ry, rz) < r2max) expected.push_back(j);
      }
    }
    sph::detail::NeighbourBuffer<S, 16> buf;  // small: the flush-and-resume protocol runs
    auto flush = [&] {
      for (int k = 0; k < buf.n; ++k) found.push_back(buf.j[k]);
      buf.n = 0;
    };
    for (std::size_t k = 0; k < list.n;) {
      k = sph::detail::compact<S, D>(xi, yi, zi, list.x.data(), list.y.data(), list.z.data(),
                                     list.j.data(), k, list.n, r2max, buf);
      if (buf.full()) flush();
    }
    flush();
    CHECK(found == expected);
    found_total += long(found.size());
  }
  CHECK(found_total > 100);
}

}  // namespace

TEST_CASE("cell candidates: one list per cell gives each particle the neighbours of its runs") {
  SUBCASE("float 2D") { cell_candidates_match_brute_force<float, 2>(false); }
  SUBCASE("float 3D") { cell_candidates_match_brute_force<float, 3>(false); }
  SUBCASE("double 2D") { cell_candidates_match_brute_force<double, 2>(false); }
  SUBCASE("double 3D") { cell_candidates_match_brute_force<double, 3>(false); }
  SUBCASE("float 3D, periodic image") { cell_candidates_match_brute_force<float, 3>(true); }
  SUBCASE("double 2D, periodic image") { cell_candidates_match_brute_force<double, 2>(true); }
}

TEST_CASE("compaction: packed neighbours match a brute-force selection") {
  SUBCASE("float 2D") { compaction_matches_brute_force<float, 2>(); }
  SUBCASE("float 3D") { compaction_matches_brute_force<float, 3>(); }
  SUBCASE("double 2D") { compaction_matches_brute_force<double, 2>(); }
  SUBCASE("double 3D") { compaction_matches_brute_force<double, 3>(); }
}
