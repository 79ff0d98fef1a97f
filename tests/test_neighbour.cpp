// Neighbour search: CellList against the O(N^2) BruteForce reference, CellGrid stencils and
// probes, degenerate sets and rejected input.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include <sph/core/error.hpp>
#include <sph/neighbour/brute_force.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <sph/neighbour/cell_list.hpp>

namespace {

template <class S, int D>
struct Config {
  using scalar = S;
  static constexpr int dim = D;
};

#define SPH_NEIGHBOUR_CONFIGS Config<float, 2>, Config<float, 3>, Config<double, 2>, Config<double, 3>

template <class S, int D>
using Points = std::vector<sph::Vec<S, D>>;

/// One visit of a callback: pair (i, j) with r_ij and r_ij^2 as passed.
template <class S, int D>
struct Hit {
  std::size_t i, j;
  sph::Vec<S, D> rij;
  S r2;
};

template <class S, int D>
bool key_less(const Hit<S, D>& a, const Hit<S, D>& b) {
  return std::tie(a.i, a.j) < std::tie(b.i, b.j);
}

/// Pairs from for_each_pair, stored as i < j (r_ij negated where the search gave j, i), sorted.
template <class S, int D, class Search>
std::vector<Hit<S, D>> pairs_of(const Search& search) {
  std::vector<Hit<S, D>> hits;
  bool self = false;
  search.for_each_pair([&](std::size_t i, std::size_t j, const sph::Vec<S, D>& rij, S r2) {
    if (i == j) self = true;
    if (i < j) {
      hits.push_back({i, j, rij, r2});
    } else {
      hits.push_back({j, i, (-rij).eval(), r2});
    }
  });
  CHECK_MESSAGE(!self, "for_each_pair visited a particle paired with itself");
  std::sort(hits.begin(), hits.end(), key_less<S, D>);
  return hits;
}

/// Neighbours of i from for_each_neighbour, sorted by j.
template <class S, int D, class Search>
std::vector<Hit<S, D>> neighbours_of(const Search& search, std::size_t i) {
  std::vector<Hit<S, D>> hits;
  search.for_each_neighbour(i, [&](std::size_t j, const sph::Vec<S, D>& rij, S r2) {
    hits.push_back({i, j, rij, r2});
  });
  std::sort(hits.begin(), hits.end(), key_less<S, D>);
  return hits;
}

template <class S, int D>
std::string describe(const Hit<S, D>& h) {
  std::ostringstream os;
  os.precision(std::numeric_limits<S>::max_digits10);
  os << "(" << h.i << ", " << h.j << ") r2 = " << h.r2 << " r_ij = [" << h.rij.transpose() << "]";
  return os.str();
}

/// Compares two sorted hit lists: same (i, j) keys exactly, no duplicates, and r_ij, r2 equal
/// to round-off. Reports the first few differences.
template <class S, int D>
void check_same_hits(const std::vector<Hit<S, D>>& got, const std::vector<Hit<S, D>>& want,
                     S tol_r, S tol_r2, const std::string& what) {
  std::vector<std::string> problems;
  const auto note = [&](const std::string& p) {
    if (problems.size() < 5) problems.push_back(p);
  };
  std::size_t duplicates = 0;
  for (std::size_t k = 1; k < got.size(); ++k) {
    if (got[k - 1].i == got[k].i && got[k - 1].j == got[k].j) {
      ++duplicates;
      note("duplicate " + describe(got[k]));
    }
  }
  std::size_t missing = 0, extra = 0, value_mismatch = 0;
  std::size_t a = 0, b = 0;
  while (a < got.size() || b < want.size()) {
    if (b == want.size() || (a < got.size() && key_less(got[a], want[b]))) {
      ++extra;
      note("extra " + describe(got[a]));
      ++a;
    } else if (a == got.size() || key_less(want[b], got[a])) {
      ++missing;
      note("missing " + describe(want[b]));
      ++b;
    } else {
      const S dr = (got[a].rij - want[b].rij).cwiseAbs().maxCoeff();
      const S dr2 = std::abs(got[a].r2 - want[b].r2);
      if (!(dr <= tol_r && dr2 <= tol_r2)) {
        ++value_mismatch;
        note("value " + describe(got[a]) + " vs " + describe(want[b]));
      }
      ++a;
      ++b;
    }
  }
  std::string detail;
  for (const auto& p : problems) detail += "\n  " + p;
  INFO(what, ": ", got.size(), " hits vs ", want.size(), " expected", detail);
  CHECK(duplicates == 0);
  CHECK(missing == 0);
  CHECK(extra == 0);
  CHECK(value_mismatch == 0);
}

/// Round-off tolerances for r_ij and r2 given the coordinate scale of the domain.
template <class S>
std::pair<S, S> tolerances(S radius, S scale) {
  const S eps = std::numeric_limits<S>::epsilon();
  return {S(8) * eps * (scale + radius), S(16) * eps * radius * (scale + radius)};
}

/// True when two sorted neighbour lists have the same j and, to round-off, the same r_ij, r2.
template <class S, int D>
bool same_list(const std::vector<Hit<S, D>>& a, const std::vector<Hit<S, D>>& b, S tol_r,
               S tol_r2) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].j != b[k].j || !((a[k].rij - b[k].rij).cwiseAbs().maxCoeff() <= tol_r) ||
        !(std::abs(a[k].r2 - b[k].r2) <= tol_r2)) {
      return false;
    }
  }
  return true;
}

/// CellList and BruteForce give the same pairs and the same neighbours of every particle; the
/// cell list's neighbour relation is exactly symmetric (r_ji == -r_ij bit for bit).
/// The per-particle lists of the cell list are checked, for every particle, against the lists
/// implied by the brute-force pairs; BruteForce::for_each_neighbour itself on a sample, to keep
/// the runtime O(N^2) once.
template <class S, int D>
void check_against_brute_force(const sph::CellList<S, D>& cells, const sph::BruteForce<S, D>& brute,
                               S scale, const std::string& what) {
  REQUIRE(cells.size() == brute.size());
  const std::size_t n = cells.size();
  const auto [tol_r, tol_r2] = tolerances(cells.radius(), scale);
  const auto pairs = pairs_of<S, D>(cells);
  const auto reference = pairs_of<S, D>(brute);
  check_same_hits(pairs, reference, tol_r, tol_r2, what + ", for_each_pair");

  // Neighbour lists implied by the reference pairs; sorted by j because the pairs are sorted.
  std::vector<std::vector<Hit<S, D>>> expected(n);
  for (const auto& h : reference) {
    expected[h.i].push_back(h);
    expected[h.j].push_back({h.j, h.i, (-h.rij).eval(), h.r2});
  }

  std::vector<std::vector<Hit<S, D>>> lists(n);
  std::size_t mismatch = 0, first_bad = 0, brute_mismatch = 0;
  for (std::size_t i = 0; i < n; ++i) {
    lists[i] = neighbours_of<S, D>(cells, i);
    if (!same_list(lists[i], expected[i], tol_r, tol_r2) && mismatch++ == 0) first_bad = i;
    if (i % 13 == 0 && !same_list(neighbours_of<S, D>(brute, i), expected[i], tol_r, tol_r2)) {
      ++brute_mismatch;
    }
  }
  if (mismatch != 0) {
    check_same_hits(lists[first_bad], expected[first_bad], tol_r, tol_r2,
                    what + ", for_each_neighbour of particle " + std::to_string(first_bad));
  }
  CHECK_MESSAGE(mismatch == 0, what, ": particles whose neighbours differ from brute force");
  CHECK_MESSAGE(brute_mismatch == 0, what, ": BruteForce for_each_neighbour and for_each_pair differ");

  // Exact symmetry: j is a neighbour of i iff i is one of j, with r_ji == -r_ij and equal r2.
  std::size_t asymmetric = 0;
  for (std::size_t i = 0; i < n; ++i) {
    for (const auto& h : lists[i]) {
      const auto& back = lists[h.j];
      const auto it = std::lower_bound(back.begin(), back.end(), Hit<S, D>{h.j, i, {}, S(0)},
                                       key_less<S, D>);
      if (it == back.end() || it->j != i || !(it->rij == -h.rij) || it->r2 != h.r2) ++asymmetric;
    }
  }
  CHECK_MESSAGE(asymmetric == 0, what, ": for_each_neighbour is not symmetric");
}

template <class S, int D>
sph::Domain<S, D> make_domain(const sph::Vec<S, D>& lo, const sph::Vec<S, D>& extent,
                              unsigned periodic_mask) {
  sph::Domain<S, D> domain;
  domain.lo = lo;
  domain.hi = lo + extent;
  for (int d = 0; d < D; ++d) domain.periodic[d] = ((periodic_mask >> d) & 1u) != 0;
  return domain;
}

/// No axis periodic, each axis alone, all axes.
template <int D>
std::vector<unsigned> periodic_masks() {
  std::vector<unsigned> masks{0u};
  for (int d = 0; d < D; ++d) masks.push_back(1u << d);
  masks.push_back((1u << D) - 1u);
  return masks;
}

template <class S, int D>
S coordinate_scale(const sph::Domain<S, D>& domain) {
  S scale = 0;
  for (int d = 0; d < D; ++d) {
    scale = std::max({scale, std::abs(domain.lo[d]), std::abs(domain.hi[d]),
                      domain.hi[d] - domain.lo[d]});
  }
  return scale;
}

template <class S, int D>
S coordinate_scale(const Points<S, D>& points) {
  S scale = 0;
  for (const auto& p : points) scale = std::max(scale, S(2) * p.cwiseAbs().maxCoeff());
  return scale;
}

template <class S, int D>
Points<S, D> uniform_cloud(const sph::Domain<S, D>& domain, std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  Points<S, D> points(n);
  for (auto& p : points) {
    for (int d = 0; d < D; ++d) {
      std::uniform_real_distribution<S> u(domain.lo[d], domain.hi[d]);
      p[d] = std::clamp(u(rng), domain.lo[d], domain.hi[d]);
    }
  }
  return points;
}

/// Both searches over a fixed domain, built from points, compared.
template <class S, int D>
void compare_in_domain(S radius, const sph::Domain<S, D>& domain, const Points<S, D>& points,
                       const std::string& what) {
  sph::CellList<S, D> cells(radius, domain);
  sph::BruteForce<S, D> brute(radius, domain);
  cells.build(points);
  brute.build(points);
  check_against_brute_force(cells, brute, coordinate_scale(domain), what);
}

/// Both searches without a domain (the cell list fits its grid to the points), compared.
template <class S, int D>
void compare_free(S radius, const Points<S, D>& points, const std::string& what) {
  sph::CellList<S, D> cells(radius);
  sph::BruteForce<S, D> brute(radius);
  cells.build(points);
  brute.build(points);
  check_against_brute_force(cells, brute, coordinate_scale(points), what);
}

std::string mask_name(unsigned mask) { return "periodic mask " + std::to_string(mask); }

template <class S, int D>
std::size_t pair_count(const sph::CellList<S, D>& cells) {
  std::size_t n = 0;
  cells.for_each_pair([&](std::size_t, std::size_t, const sph::Vec<S, D>&, S) { ++n; });
  return n;
}

}  // namespace

TEST_CASE_TEMPLATE("CellList matches BruteForce on random uniform clouds", T,
                   SPH_NEIGHBOUR_CONFIGS) {
  using S = typename T::scalar;
  constexpr int D = T::dim;
  const std::size_t n = D == 2 ? 700 : 1000;
  sph::Vec<S, D> lo, extent;
  for (int d = 0; d < D; ++d) {
    lo[d] = S(-0.7) + S(0.9) * S(d);
    extent[d] = S(1.0) + S(0.15) * S(d);
  }
  // About 20 neighbours per particle.
  const S radius = D == 2 ? S(0.1) : S(0.17);
  for (const unsigned mask : periodic_masks<D>()) {
    const auto domain = make_domain<S, D>(lo, extent, mask);
    const auto points = uniform_cloud(domain, n, 11u + mask);
    compare_in_domain(radius, domain, points, "uniform, " + mask_name(mask));
    if (mask == 0) compare_free(radius, points, "uniform, no domain");
  }
  // A domain that is an exact multiple of the radius, and a radius just above an exact fit.
  const S r1 = S(0.125);
  const auto exact = make_domain<S, D>(lo, sph::Vec<S, D>::Constant(S(8) * r1), (1u << D) - 1u);
  const auto points = uniform_cloud(exact, n, 5u);
  compare_in_domain(r1, exact, points, "uniform, extent = 8 radius, all periodic");
  compare_in_domain(std::nextafter(r1, S(1)), exact, points, "uniform, radius just above 1/8");
  compare_in_domain(std::nextafter(r1, S(0)), make_domain<S, D>(lo, exact.hi - lo, 0u), points,
                    "uniform, radius just below 1/8, not periodic");
}

TEST_CASE_TEMPLATE("CellList matches BruteForce on lattices with particles on cell borders", T,
                   SPH_NEIGHBOUR_CONFIGS) {
  using S = typename T::scalar;
  constexpr int D = T::dim;
  const int cells_per_axis = D == 2 ? 8 : 4;
  // A radius that is exact in binary and two that are not; the lattice fills the closed box,
  // so it has particles on the upper faces and, on periodic axes, pairs at distance 0.
  // (Three radii and spacings down to radius/3 in 2D; fewer in 3D, to keep the test fast.)
  const std::vector<S> radii = D == 2 ? std::vector<S>{S(0.5), S(0.1), S(1) / S(3)}
                                      : std::vector<S>{S(0.5), S(0.1)};
  const std::vector<int> subdivisions = D == 2 ? std::vector<int>{1, 2, 3} : std::vector<int>{1, 2};
  for (const S radius : radii) {
    for (const unsigned mask : periodic_masks<D>()) {
      const auto domain = make_domain<S, D>(sph::Vec<S, D>::Constant(S(0.3)),
                                            sph::Vec<S, D>::Constant(S(cells_per_axis) * radius), mask);
      sph::CellList<S, D> probe(radius, domain);
      for (const int per_radius : subdivisions) {
        for (const bool on_grid : {false, true}) {
          // Spacing radius / k, or half a cell of the actual grid so every other particle lies
          // on a cell border.
          std::array<S, D> spacing;
          for (int d = 0; d < D; ++d) {
            spacing[d] = on_grid ? probe.grid().cell_size(d) / S(per_radius)
                                 : radius / S(per_radius);
          }
          Points<S, D> points;
          const int per_axis = (on_grid ? probe.grid().cells(0) : cells_per_axis) * per_radius + 1;
          int total = 1;
          for (int d = 0; d < D; ++d) total *= per_axis;
          for (int t = 0; t < total; ++t) {
            sph::Vec<S, D> x;
            int code = t;
            for (int d = 0; d < D; ++d, code /= per_axis) {
              x[d] = std::min(domain.lo[d] + S(code % per_axis) * spacing[d], domain.hi[d]);
            }
            points.push_back(x);
          }
          const std::string what = "lattice, radius " + std::to_string(radius) + ", spacing " +
                                   (on_grid ? "cell/" : "radius/") + std::to_string(per_radius) +
                                   ", " + mask_name(mask);
          compare_in_domain(radius, domain, points, what);
          if (mask == 0 && !on_grid) compare_free(radius, points, what + ", no domain");
        }
      }
    }
  }
}

TEST_CASE_TEMPLATE("CellList finds pairs just inside the radius across cell borders", T,
                   SPH_NEIGHBOUR_CONFIGS) {
  // Particles a few ulps either side of cell borders, each with partners a few ulps less than
  // R away along axis 0: the pairs whose computed distance is below R must all be found, even
  // where the domain is an exact multiple of R and rounding blurs which cell a particle is in.
  using S = typename T::scalar;
  constexpr int D = T::dim;
  std::mt19937 rng(41);
  for (const S radius : {S(0.1), S(0.3), S(1) / S(3), S(2.07215), S(0.0269436)}) {
    for (const int cells_per_axis : {4, 7, 20}) {
      for (const unsigned mask : {0u, 1u}) {
        const S lo0 = S(-0.37) * radius * S(cells_per_axis);
        sph::Vec<S, D> lo = sph::Vec<S, D>::Constant(lo0);
        sph::Vec<S, D> extent = sph::Vec<S, D>::Constant(S(cells_per_axis) * radius);
        const auto domain = make_domain<S, D>(lo, extent, mask);
        sph::CellList<S, D> probe(radius, domain);
        const auto& grid = probe.grid();
        Points<S, D> points;
        std::uniform_int_distribution<int> border(0, grid.cells(0));
        for (int t = 0; t < 16; ++t) {
          const S b = std::min(domain.lo[0] + S(border(rng)) * grid.cell_size(0), domain.hi[0]);
          for (int u = -2; u <= 2; ++u) {
            S x = b;
            for (int q = 0; q < std::abs(u); ++q) x = std::nextafter(x, u < 0 ? S(-1e30) : S(1e30));
            S ahead = x + radius, behind = x - radius;
            for (int q = 0; q < t % 4; ++q) {
              ahead = std::nextafter(ahead, S(-1e30));
              behind = std::nextafter(behind, S(1e30));
            }
            for (const S c : {x, ahead, behind}) {
              if (!(c >= domain.lo[0] && c <= domain.hi[0])) continue;
              sph::Vec<S, D> p = sph::Vec<S, D>::Constant(domain.lo[1] + S(0.5) * grid.cell_size(1));
              p[0] = c;
              points.push_back(p);
            }
          }
        }
        compare_in_domain(radius, domain, points,
                          "borders, radius " + std::to_string(radius) + ", " +
                              std::to_string(cells_per_axis) + " radii, " + mask_name(mask));
      }
    }
  }
}

TEST_CASE_TEMPLATE("CellList matches BruteForce on clustered sets", T, SPH_NEIGHBOUR_CONFIGS) {
  using S = typename T::scalar;
  constexpr int D = T::dim;
  const S radius = S(0.2);
  const std::size_t n = 250;
  std::mt19937 rng(3);
  std::uniform_real_distribution<S> u(S(-1), S(1));
  const auto domain_all = make_domain<S, D>(sph::Vec<S, D>::Zero(), sph::Vec<S, D>::Ones(), 0u);

  SUBCASE("all particles in one cell") {
    Points<S, D> points(n);
    for (auto& p : points) {
      for (int d = 0; d < D; ++d) p[d] = S(0.53) + S(0.05) * u(rng);
    }
    for (const unsigned mask : periodic_masks<D>()) {
      compare_in_domain(radius, make_domain<S, D>(domain_all.lo, domain_all.hi, mask), points,
                        "one cell, " + mask_name(mask));
    }
    compare_free(radius, points, "one cell, no domain");
    sph::CellList<S, D> cells(radius);
    cells.build(points);
    CHECK(pair_count(cells) == n * (n - 1) / 2);
  }
  SUBCASE("all particles at the same point") {
    const Points<S, D> points(40, sph::Vec<S, D>::Constant(S(0.25)));
    compare_in_domain(radius, domain_all, points, "coincident");
    compare_free(radius, points, "coincident, no domain");
    sph::CellList<S, D> cells(radius);
    cells.build(points);
    CHECK(pair_count(cells) == 40 * 39 / 2);
    cells.for_each_pair([&](std::size_t, std::size_t, const sph::Vec<S, D>& rij, S r2) {
      CHECK(r2 == S(0));
      CHECK(rij.isZero(0));
    });
  }
  SUBCASE("clusters in opposite corners of a periodic box") {
    // Half the particles near lo, half near hi (some exactly on the faces): on periodic axes
    // they are neighbours only through the wrap.
    Points<S, D> points;
    for (std::size_t k = 0; k < n; ++k) {
      sph::Vec<S, D> p;
      for (int d = 0; d < D; ++d) {
        const S offset = S(0.04) * (u(rng) + S(1));
        p[d] = k % 2 == 0 ? offset : S(1) - offset;
        if (k % 7 == 0) p[d] = k % 2 == 0 ? S(0) : S(1);
      }
      points.push_back(p);
    }
    for (const unsigned mask : periodic_masks<D>()) {
      compare_in_domain(radius, make_domain<S, D>(domain_all.lo, domain_all.hi, mask), points,
                        "corners, " + mask_name(mask));
    }
    compare_free(radius, points, "corners, no domain");
  }
}

TEST_CASE_TEMPLATE("CellList accepts positions on the domain's faces", T, SPH_NEIGHBOUR_CONFIGS) {
  using S = typename T::scalar;
  constexpr int D = T::dim;
  const S radius = S(0.15);
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> face(0, 5);
  for (const unsigned mask : periodic_masks<D>()) {
    const auto domain = make_domain<S, D>(sph::Vec<S, D>::Constant(S(-0.35)),
                                          sph::Vec<S, D>::Constant(S(1.1)), mask);
    auto points = uniform_cloud(domain, 400, 23u);
    // Snap coordinates to the upper face (most) or the lower face, corners included.
    for (auto& p : points) {
      for (int d = 0; d < D; ++d) {
        const int f = face(rng);
        if (f <= 1) p[d] = domain.hi[d];
        if (f == 2) p[d] = domain.lo[d];
      }
    }
    points.push_back(domain.hi);
    points.push_back(domain.lo);
    compare_in_domain(radius, domain, points, "faces, " + mask_name(mask));

    sph::CellList<S, D> cells(radius, domain);
    cells.build(points);
    const auto top = cells.grid().coords(domain.hi);
    for (int d = 0; d < D; ++d) CHECK(top[d] == cells.grid().cells(d) - 1);
    if (mask == (1u << D) - 1u) {
      // lo and hi are the same point of the periodic box.
      bool found = false;
      cells.for_each_neighbour(points.size() - 1, [&](std::size_t j, const sph::Vec<S, D>&, S r2) {
        if (j == points.size() - 2) found = r2 == S(0);
      });
      CHECK(found);
    }
  }
}

TEST_CASE_TEMPLATE("Empty and one-particle sets have no neighbours", T, SPH_NEIGHBOUR_CONFIGS) {
  using S = typename T::scalar;
  constexpr int D = T::dim;
  const S radius = S(0.3);
  const auto domain = make_domain<S, D>(sph::Vec<S, D>::Zero(), sph::Vec<S, D>::Ones(), (1u << D) - 1u);
  const Points<S, D> none;
  const Points<S, D> one{sph::Vec<S, D>::Constant(S(0.5))};
  const Points<S, D> some = uniform_cloud(domain, 50, 1u);
  std::size_t calls = 0;
  const auto count_pair = [&](std::size_t, std::size_t, const sph::Vec<S, D>&, S) { ++calls; };
  const auto count_neighbour = [&](std::size_t, const sph::Vec<S, D>&, S) { ++calls; };

  sph::CellList<S, D> fitted(radius);
  sph::CellList<S, D> boxed(radius, domain);
  sph::BruteForce<S, D> brute(radius, domain);
  for (int pass = 0; pass < 2; ++pass) {  // the second pass rebuilds after a non-empty set
    fitted.build(none);
    boxed.build(none);
    brute.build(none);
    CHECK(fitted.size() == 0);
    CHECK(boxed.size() == 0);
    CHECK(brute.size() == 0);
    fitted.for_each_pair(count_pair);
    boxed.for_each_pair(count_pair);
    brute.for_each_pair(count_pair);
    fitted.for_each_near(sph::Vec<S, D>::Constant(S(0.5)), count_neighbour);
    boxed.for_each_near(sph::Vec<S, D>::Constant(S(0.5)), count_neighbour);
    CHECK(calls == 0);

    fitted.build(one);
    boxed.build(one);
    brute.build(one);
    CHECK(fitted.size() == 1);
    CHECK(boxed.size() == 1);
    fitted.for_each_pair(count_pair);
    boxed.for_each_pair(count_pair);
    brute.for_each_pair(count_pair);
    fitted.for_each_neighbour(0, count_neighbour);
    boxed.for_each_neighbour(0, count_neighbour);
    brute.for_each_neighbour(0, count_neighbour);
    CHECK(calls == 0);
    // A probe at the particle finds it.
    boxed.for_each_near(one[0], count_neighbour);
    fitted.for_each_near(one[0], count_neighbour);
    CHECK(calls == 2);
    calls = 0;

    fitted.build(some);
    boxed.build(some);
    CHECK(pair_count(fitted) > 0);
    CHECK(pair_count(boxed) > 0);
  }
}

TEST_CASE_TEMPLATE("for_each_near on probe points matches a brute-force scan", T,
                   SPH_NEIGHBOUR_CONFIGS) {
  using S = typename T::scalar;
  constexpr int D = T::dim;
  const S radius = D == 2 ? S(0.12) : S(0.2);
  for (const unsigned mask : periodic_masks<D>()) {
    sph::Vec<S, D> lo, extent;
    for (int d = 0; d < D; ++d) {
      lo[d] = S(0.4) * S(d) - S(0.2);
      extent[d] = S(1.2) - S(0.1) * S(d);
    }
    const auto domain = make_domain<S, D>(lo, extent, mask);
    const auto points = uniform_cloud(domain, 600, 31u + mask);
    sph::CellList<S, D> cells(radius, domain);
    cells.build(points);
    const auto& grid = cells.grid();

    // Random probes, probes on cell borders and on the faces and corners, particles' positions.
    auto probes = uniform_cloud(domain, 150, 97u + mask);
    std::mt19937 rng(5);
    for (int k = 0; k < 60; ++k) {
      sph::Vec<S, D> x;
      for (int d = 0; d < D; ++d) {
        std::uniform_int_distribution<int> border(0, grid.cells(d));
        x[d] = std::min(domain.lo[d] + S(border(rng)) * grid.cell_size(d), domain.hi[d]);
      }
      probes.push_back(x);
    }
    probes.push_back(domain.lo);
    probes.push_back(domain.hi);
    probes.insert(probes.end(), points.begin(), points.begin() + 20);

    const auto [tol_r, tol_r2] = tolerances(radius, coordinate_scale(domain));
    for (std::size_t p = 0; p < probes.size(); ++p) {
      const auto& x = probes[p];
      std::vector<Hit<S, D>> got, want;
      cells.for_each_near(x, [&](std::size_t j, const sph::Vec<S, D>& r, S r2) {
        got.push_back({0, j, r, r2});
      });
      for (std::size_t j = 0; j < points.size(); ++j) {
        sph::Vec<S, D> r = x - points[j];
        for (int d = 0; d < D; ++d) {
          if (!domain.periodic[d]) continue;
          const S period = domain.hi[d] - domain.lo[d];
          r[d] -= period * std::round(r[d] / period);
        }
        const S r2 = r.squaredNorm();
        if (r2 < radius * radius) want.push_back({0, j, r, r2});
      }
      std::sort(got.begin(), got.end(), key_less<S, D>);
      check_same_hits(got, want, tol_r, tol_r2, "probe " + std::to_string(p) + ", " + mask_name(mask));
    }
    // A probe outside the domain finds nothing.
    std::size_t outside = 0;
    cells.for_each_near((domain.hi + sph::Vec<S, D>::Constant(S(0.01))).eval(),
                        [&](std::size_t, const sph::Vec<S, D>&, S) { ++outside; });
    CHECK(outside == 0);
  }
}

TEST_CASE_TEMPLATE("CellGrid numbering, point location and 3^D stencil runs", T,
                   SPH_NEIGHBOUR_CONFIGS) {
  using S = typename T::scalar;
  constexpr int D = T::dim;
  const S radius = S(0.25);
  for (const unsigned mask : periodic_masks<D>()) {
    sph::Vec<S, D> lo, extent;
    for (int d = 0; d < D; ++d) {
      lo[d] = S(1.5) - S(d);
      extent[d] = S(0.75) + S(0.5) * S(d) + S(0.01);  // 3, 5, 7 cells
    }
    const auto domain = make_domain<S, D>(lo, extent, mask);
    const sph::CellGrid<S, D> grid(domain, radius);
    std::size_t count = 1;
    for (int d = 0; d < D; ++d) {
      CHECK(grid.cells(d) == 3 + 2 * d);
      CHECK(grid.cell_size(d) >= radius);
      CHECK(grid.cell_size(d) * S(grid.cells(d)) ==
            doctest::Approx(double(extent[d])).epsilon(1e-6));
      count *= std::size_t(grid.cells(d));
    }
    CHECK(grid.cell_count() == count);

    for (std::size_t c = 0; c < grid.cell_count(); ++c) {
      const auto cc = grid.coords_of_linear(c);
      REQUIRE(grid.linear(cc) == c);
      // The centre of a cell is located in it.
      sph::Vec<S, D> centre;
      for (int d = 0; d < D; ++d) centre[d] = lo[d] + (S(cc[d]) + S(0.5)) * grid.cell_size(d);
      CHECK(grid.contains(centre));
      CHECK(grid.coords(centre) == cc);

      // Expected stencil: every cell within one step on each axis, wrapped on periodic axes,
      // with the shift that brings it next to c.
      std::set<std::pair<std::size_t, std::vector<long long>>> want;
      for (int code = 0; code < (D == 2 ? 9 : 27); ++code) {
        typename sph::CellGrid<S, D>::Coords nc;
        std::vector<long long> shift(D, 0);
        bool inside = true;
        int rest = code;
        for (int d = 0; d < D; ++d, rest /= 3) {
          int k = cc[d] + rest % 3 - 1;
          if (k < 0 || k >= grid.cells(d)) {
            if (!domain.periodic[d]) {
              inside = false;
              break;
            }
            shift[d] = k < 0 ? -1 : 1;
            k = (k + grid.cells(d)) % grid.cells(d);
          }
          nc[d] = k;
        }
        if (inside) want.insert({grid.linear(nc), shift});
      }
      std::multiset<std::pair<std::size_t, std::vector<long long>>> got;
      bool shifts_exact = true;
      grid.for_each_neighbour_run(cc, [&](std::size_t first, std::size_t last,
                                          const sph::Vec<S, D>& shift) {
        CHECK(first <= last);
        CHECK(last - first <= 2);
        std::vector<long long> units(D, 0);
        for (int d = 0; d < D; ++d) {
          const S period = domain.hi[d] - domain.lo[d];
          units[d] = shift[d] == 0 ? 0 : (shift[d] == period ? 1 : (shift[d] == -period ? -1 : 99));
          if (units[d] == 99) shifts_exact = false;
        }
        for (std::size_t k = first; k <= last; ++k) got.insert({k, units});
      });
      CHECK(shifts_exact);
      CHECK(got.size() == want.size());  // no cell visited twice
      CHECK(std::set<std::pair<std::size_t, std::vector<long long>>>(got.begin(), got.end()) == want);
    }
    // The upper face belongs to the last cell, the lower face to the first.
    const auto top = grid.coords(domain.hi);
    const auto bottom = grid.coords(domain.lo);
    for (int d = 0; d < D; ++d) {
      CHECK(top[d] == grid.cells(d) - 1);
      CHECK(bottom[d] == 0);
    }
    CHECK(grid.contains(domain.hi));
    CHECK_FALSE(grid.contains((domain.hi + sph::Vec<S, D>::Constant(S(1e-3))).eval()));
  }
}

TEST_CASE("CellBins counting sort is stable and complete") {
  sph::detail::CellBins bins;
  bins.keys = {3, 1, 3, 0, 1, 1, 4, 3, 0};
  bins.sort(6);
  CHECK(bins.order == std::vector<std::uint32_t>{3, 8, 1, 4, 5, 0, 2, 7, 6});
  CHECK(bins.begin(0) == 0);
  CHECK(bins.end(0) == 2);
  CHECK(bins.begin(2) == bins.end(2));  // empty cell
  CHECK(bins.begin(5) == 9);
  CHECK(bins.end(5) == 9);
  bins.keys.clear();
  bins.sort(2);
  CHECK(bins.order.empty());
  CHECK(bins.end(1) == 0);
}

TEST_CASE_TEMPLATE("Neighbour searches reject bad input", T, SPH_NEIGHBOUR_CONFIGS) {
  using S = typename T::scalar;
  constexpr int D = T::dim;
  const auto domain = make_domain<S, D>(sph::Vec<S, D>::Zero(), sph::Vec<S, D>::Ones(), 0u);
  const auto periodic = make_domain<S, D>(sph::Vec<S, D>::Zero(), sph::Vec<S, D>::Ones(), 1u);
  using CellList = sph::CellList<S, D>;  // no commas inside the assertion macros
  using BruteForce = sph::BruteForce<S, D>;
  using CellGrid = sph::CellGrid<S, D>;

  SUBCASE("radius must be finite and > 0") {
    const S inf = std::numeric_limits<S>::infinity();
    for (const S r : {S(0), S(-0.0), S(-0.1), std::numeric_limits<S>::quiet_NaN(), inf, -inf}) {
      CAPTURE(r);
      CHECK_THROWS_WITH_AS(CellList{r}, doctest::Contains("radius"), sph::invalid_argument);
      CHECK_THROWS_WITH_AS(CellList(r, domain), doctest::Contains("radius"),
                           sph::invalid_argument);
      CHECK_THROWS_WITH_AS(BruteForce{r}, doctest::Contains("radius"), sph::invalid_argument);
      CHECK_THROWS_WITH_AS(BruteForce(r, domain), doctest::Contains("radius"),
                           sph::invalid_argument);
      CHECK_THROWS_WITH_AS(CellGrid(domain, r), doctest::Contains("radius"),
                           sph::invalid_argument);
    }
  }

  SUBCASE("a non-finite position names the particle") {
    for (const S bad : {std::numeric_limits<S>::quiet_NaN(), std::numeric_limits<S>::infinity(),
                        -std::numeric_limits<S>::infinity()}) {
      for (int axis = 0; axis < D; ++axis) {
        auto points = uniform_cloud(domain, 10, 2u);
        points[7][axis] = bad;
        CAPTURE(bad);
        CAPTURE(axis);
        CellList fitted(S(0.2));
        CellList boxed(S(0.2), domain);
        BruteForce brute(S(0.2));
        CHECK_THROWS_WITH_AS(fitted.build(points), doctest::Contains("particle 7"), sph::invalid_argument);
        CHECK_THROWS_WITH_AS(boxed.build(points), doctest::Contains("particle 7"), sph::invalid_argument);
        CHECK_THROWS_WITH_AS(brute.build(points), doctest::Contains("particle 7"), sph::invalid_argument);
      }
    }
  }

  SUBCASE("a position outside a fixed domain names the particle") {
    for (const auto& box : {domain, periodic}) {
      for (int axis = 0; axis < D; ++axis) {
        for (const S bad : {S(-0.01), S(1.01), std::nextafter(S(1), S(2)),
                            std::nextafter(S(0), S(-1)), S(1e30)}) {
          auto points = uniform_cloud(domain, 10, 4u);
          points[7][axis] = bad;
          CAPTURE(bad);
          CAPTURE(axis);
          CellList cells(S(0.2), box);
          CHECK_THROWS_WITH_AS(cells.build(points), doctest::Contains("particle 7"), sph::invalid_argument);
        }
      }
    }
  }

  SUBCASE("a periodic axis must be longer than 3 radii") {
    for (int axis = 0; axis < D; ++axis) {
      auto box = make_domain<S, D>(sph::Vec<S, D>::Zero(), sph::Vec<S, D>::Ones(), 1u << axis);
      for (const S r : {S(0.34), S(0.5), S(1), S(2)}) {
        CAPTURE(r);
        CHECK_THROWS_WITH_AS(CellList(r, box), doctest::Contains("periodic"),
                             sph::invalid_argument);
        CHECK_THROWS_AS(CellGrid(box, r), sph::invalid_argument);
      }
      CHECK_NOTHROW(CellList(S(0.33), box));
      // The same lengths are fine on a non-periodic axis.
      box.periodic[axis] = false;
      CHECK_NOTHROW(CellList(S(2), box));
    }
  }

  SUBCASE("an inverted or non-finite domain") {
    auto inverted = domain;
    inverted.hi[D - 1] = S(-1);
    CHECK_THROWS_WITH_AS(CellList(S(0.2), inverted), doctest::Contains("axis"),
                         sph::invalid_argument);
    auto nan = domain;
    nan.lo[0] = std::numeric_limits<S>::quiet_NaN();
    CHECK_THROWS_AS(CellList(S(0.2), nan), sph::invalid_argument);
    // Too many cells.
    CHECK_THROWS_AS(CellList(S(1e-9), domain), sph::invalid_argument);
  }
}
