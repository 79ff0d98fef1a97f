// The distributed layer's decomposition, without MPI: the Hilbert curve against its defining
// properties, the balance bound of the curve cuts, and the halo against a brute-force search of
// every particle within reach.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <map>
#include <random>
#include <set>
#include <sph/core/error.hpp>
#include <sph/distributed/decomposition.hpp>
#include <sph/distributed/hilbert.hpp>
#include <sph/distributed/id_index.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <string>
#include <vector>

namespace {

using sph::distributed::CurveDecomposition;

template <int D>
void check_hilbert_curve(int bits) {
  const std::uint32_t n = std::uint32_t(1) << bits;
  std::size_t cells = 1;
  for (int d = 0; d < D; ++d) cells *= n;
  std::vector<std::array<std::uint32_t, D>> at(cells);
  std::vector<bool> seen(cells, false);
  for (std::size_t linear = 0; linear < cells; ++linear) {
    std::array<std::uint32_t, D> c;
    std::size_t rest = linear;
    for (int d = 0; d < D; ++d) {
      c[std::size_t(d)] = std::uint32_t(rest % n);
      rest /= n;
    }
    const std::uint64_t h = sph::distributed::hilbert_index<D>(c, bits);
    REQUIRE(h < cells);
    REQUIRE_FALSE(seen[h]);  // a bijection onto [0, 2^(D bits))
    seen[h] = true;
    at[h] = c;
  }
  for (std::size_t k = 1; k < cells; ++k) {
    int distance = 0;
    for (int d = 0; d < D; ++d) {
      distance += std::abs(int(at[k][std::size_t(d)]) - int(at[k - 1][std::size_t(d)]));
    }
    INFO("D = ", D, ", bits = ", bits, ", curve position ", k);
    REQUIRE(distance == 1);  // consecutive positions are face neighbours
  }
}

/// A domain of 17 x 9 x 6 cells of edge 1 (axes 1 periodic where asked), random work per cell.
sph::CellGrid<double, 3> grid_3d(bool periodic) {
  sph::Domain<double, 3> dom;
  dom.lo = {0, 0, 0};
  dom.hi = {17.5, 9.5, 6.5};
  dom.periodic = {false, periodic, false};
  return sph::CellGrid<double, 3>(dom, 1.0);
}

std::vector<double> random_work(std::size_t cells, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<double> work(cells);
  for (auto& w : work) w = u(rng) < 0.3 ? 0.0 : 100 * u(rng);  // a third of the cells are empty
  return work;
}

}  // namespace

TEST_CASE("Hilbert curve: a bijection whose consecutive cells are face neighbours, 2D and 3D") {
  for (int bits = 1; bits <= 5; ++bits) check_hilbert_curve<2>(bits);
  for (int bits = 1; bits <= 4; ++bits) check_hilbert_curve<3>(bits);
  CHECK(sph::distributed::hilbert_bits_for(1) == 1);
  CHECK(sph::distributed::hilbert_bits_for(16) == 4);
  CHECK(sph::distributed::hilbert_bits_for(17) == 5);
  CHECK_THROWS_WITH_AS(sph::distributed::hilbert_index<3>({0, 0, 0}, 22),
                       "sph: Hilbert curve bits per axis = 22: must be in [1, 21]",
                       sph::invalid_argument);
}

TEST_CASE("curve decomposition: every cell owned once, pieces contiguous, work within the bound") {
  const auto grid = grid_3d(false);
  const auto work = random_work(grid.cell_count(), 7);
  const double total = [&] {
    double t = 0;
    for (double w : work) t += w;
    return t;
  }();
  const double largest_cell = *std::max_element(work.begin(), work.end());
  for (int ranks : {1, 2, 3, 4, 7, 16, 64}) {
    const CurveDecomposition<double, 3> dec(grid, work, ranks);
    std::vector<int> owners(grid.cell_count(), -1);
    for (int r = 0; r < ranks; ++r) {
      REQUIRE_FALSE(dec.cells_of(r).empty());
      for (const auto c : dec.cells_of(r)) {
        REQUIRE(owners[c] == -1);
        owners[c] = r;
        REQUIRE(dec.owner(c) == r);
      }
    }
    CHECK(std::count(owners.begin(), owners.end(), -1) == 0);
    const auto per_rank = dec.work_per_rank(work);
    double sum = 0;
    for (double w : per_rank) {
      sum += w;
      INFO("ranks = ", ranks, ", work ", w, ", share ", total / ranks);
      CHECK(w <= total / ranks + largest_cell);
    }
    CHECK(sum == doctest::Approx(total).epsilon(1e-12));
    // deterministic: the same input gives the same pieces
    const CurveDecomposition<double, 3> again(grid, work, ranks);
    for (std::size_t c = 0; c < grid.cell_count(); ++c) REQUIRE(again.owner(c) == dec.owner(c));
  }
  // uniform work: the pieces differ by at most one cell's work
  const std::vector<double> uniform(grid.cell_count(), 1.0);
  const CurveDecomposition<double, 3> even(grid, uniform, 8);
  const auto per_rank = even.work_per_rank(uniform);
  const auto [lo, hi] = std::minmax_element(per_rank.begin(), per_rank.end());
  CHECK(*hi - *lo <= 1.0);
  CHECK(sph::distributed::imbalance(per_rank) <= 1.0 + 8.0 / double(grid.cell_count()));
}

TEST_CASE("curve decomposition: the halo holds every particle within reach of an owned one") {
  for (bool periodic : {false, true}) {
    const auto grid = grid_3d(periodic);
    const auto& dom = grid.domain();
    std::mt19937 rng(11);
    std::vector<sph::Vec<double, 3>> x(3000);
    for (auto& p : x) {
      for (int d = 0; d < 3; ++d) {
        p[d] = std::uniform_real_distribution<double>(dom.lo[d], dom.hi[d])(rng);
      }
    }
    auto cell_of = [&](const sph::Vec<double, 3>& p) {
      return grid.linear(grid.coords([&](int d) { return p[d]; }));
    };
    const double reach = 1.0;  // the cell edge is at least the reach
    const auto work = random_work(grid.cell_count(), 3);
    for (int ranks : {2, 3, 5}) {
      const CurveDecomposition<double, 3> dec(grid, work, ranks);
      for (int r = 0; r < ranks; ++r) {
        const auto halo = dec.halo_cells(r);
        const std::set<std::uint32_t> halo_set(halo.begin(), halo.end());
        for (const auto c : halo) CHECK(dec.owner(c) != r);
        for (std::size_t c = 0; c < grid.cell_count(); ++c) {
          const auto dest = dec.halo_destinations(c);
          const bool listed = std::find(dest.begin(), dest.end(), r) != dest.end();
          REQUIRE(listed == (halo_set.count(std::uint32_t(c)) == 1));
        }
        std::size_t missing = 0, checked = 0;
        for (const auto& xi : x) {
          if (dec.owner(cell_of(xi)) != r) continue;
          for (const auto& xj : x) {
            sph::Vec<double, 3> rij = xi - xj;
            const double period = dom.hi[1] - dom.lo[1];
            if (periodic) rij[1] -= period * std::round(rij[1] / period);  // minimum image
            if (rij.norm() >= reach) continue;
            ++checked;
            const auto cj = cell_of(xj);
            if (dec.owner(cj) != r && halo_set.count(std::uint32_t(cj)) == 0) ++missing;
          }
        }
        INFO("periodic = ", periodic, ", ranks = ", ranks, ", rank ", r);
        CHECK(checked > 0);
        CHECK(missing == 0);
      }
    }
  }
}

TEST_CASE(
    "curve decomposition: with far reads the halo also holds every particle within reach of a "
    "ghost node") {
  for (bool periodic : {false, true}) {
    const auto grid = grid_3d(periodic);
    const auto& dom = grid.domain();
    std::mt19937 rng(17);
    auto inside = [&] {
      sph::Vec<double, 3> p;
      for (int d = 0; d < 3; ++d) {
        p[d] = std::uniform_real_distribution<double>(dom.lo[d], dom.hi[d])(rng);
      }
      return p;
    };
    std::vector<sph::Vec<double, 3>> x(3000), wall(400), offset(400);
    for (auto& p : x) p = inside();
    // ghost nodes up to 2.5 cells away along each axis: beyond the 3^D stencil of the wall's
    // cell; a few outside the grid, which read nothing
    std::uniform_real_distribution<double> reach_out(-2.5, 2.5);
    for (std::size_t k = 0; k < wall.size(); ++k) {
      wall[k] = inside();
      for (int d = 0; d < 3; ++d) offset[k][d] = reach_out(rng);
    }
    auto cell_of = [&](const sph::Vec<double, 3>& p) {
      return grid.linear(grid.coords([&](int d) { return p[d]; }));
    };
    const auto reads = sph::distributed::ghost_node_reads<double, 3>(grid, wall, offset);
    std::size_t beyond_stencil = 0;
    for (const auto& f : reads) {
      const auto a = grid.coords_of_linear(f.from), b = grid.coords_of_linear(f.at);
      for (int d = 0; d < 3; ++d) {
        if (std::abs(a[std::size_t(d)] - b[std::size_t(d)]) > 1) {
          ++beyond_stencil;
          break;
        }
      }
    }
    CHECK(beyond_stencil > 100);  // the test needs ghost nodes the 3^D halo misses
    const double reach = 1.0;
    const auto work = random_work(grid.cell_count(), 5);
    for (int ranks : {2, 3, 5}) {
      const CurveDecomposition<double, 3> plain(grid, work, ranks);
      const CurveDecomposition<double, 3> dec(grid, work, ranks, reads);
      for (int r = 0; r < ranks; ++r) {
        INFO("periodic = ", periodic, ", ranks = ", ranks, ", rank ", r);
        CHECK(dec.cells_of(r).size() == plain.cells_of(r).size());  // the cuts do not move
        const auto halo = dec.halo_cells(r);
        const std::set<std::uint32_t> halo_set(halo.begin(), halo.end());
        for (const auto c : halo) CHECK(dec.owner(c) != r);
        for (const auto c : plain.halo_cells(r)) CHECK(halo_set.count(c) == 1);
        for (std::size_t c = 0; c < grid.cell_count(); ++c) {
          const auto dest = dec.halo_destinations(c);
          const bool listed = std::find(dest.begin(), dest.end(), r) != dest.end();
          REQUIRE(listed == (halo_set.count(std::uint32_t(c)) == 1));
        }
        auto held = [&](const sph::Vec<double, 3>& p) {
          const auto c = cell_of(p);
          return dec.owner(c) == r || halo_set.count(std::uint32_t(c)) == 1;
        };
        std::size_t missing = 0, checked = 0;
        for (std::size_t k = 0; k < wall.size(); ++k) {
          if (dec.owner(cell_of(wall[k])) != r) continue;
          const sph::Vec<double, 3> ghost = wall[k] + offset[k];
          if (!grid.contains([&](int d) { return ghost[d]; })) continue;
          for (const auto& xj : x) {
            sph::Vec<double, 3> rij = ghost - xj;
            const double period = dom.hi[1] - dom.lo[1];
            if (periodic) rij[1] -= period * std::round(rij[1] / period);  // minimum image
            if (rij.norm() >= reach) continue;
            ++checked;
            if (!held(xj)) ++missing;
          }
        }
        CHECK(checked > 0);
        CHECK(missing == 0);
      }
    }
  }
}

TEST_CASE("ghost_node_reads: one pair per wall cell and ghost cell, none for the same cell") {
  const auto grid = grid_3d(false);
  const std::vector<sph::Vec<double, 3>> wall = {
      {0.5, 0.5, 0.5}, {0.7, 0.5, 0.5}, {0.5, 0.5, 0.5}, {3.5, 3.5, 3.5}};
  const std::vector<sph::Vec<double, 3>> offset = {
      {2.0, 0, 0}, {1.9, 0, 0}, {0.2, 0, 0}, {0, 0, -10}};  // same, same, own cell, outside
  const auto reads = sph::distributed::ghost_node_reads<double, 3>(grid, wall, offset);
  REQUIRE(reads.size() == 1);
  CHECK(reads[0].from == grid.linear(grid.coords([](int) { return 0.5; })));
  CHECK(reads[0].at == grid.linear(grid.coords([](int d) { return d == 0 ? 2.5 : 0.5; })));
  CHECK_THROWS_WITH_AS(
      (sph::distributed::ghost_node_reads<double, 3>(grid, wall, std::span(offset).first(2))),
      doctest::Contains("ghost offsets"), std::invalid_argument);
  const std::vector<double> work(grid.cell_count(), 1.0);
  const auto cells = std::uint32_t(grid.cell_count());
  using Dec = CurveDecomposition<double, 3>;
  const std::vector<sph::distributed::FarRead> outside = {{0, cells}};
  const std::string named = "far read (0, " + std::to_string(cells) + ")";
  CHECK_THROWS_WITH_AS(Dec(grid, work, 2, outside), doctest::Contains(named.c_str()),
                       std::invalid_argument);
}

TEST_CASE("pair_loop_work: the candidates of each cell's particles, counted particle by particle") {
  sph::Domain<float, 2> dom;
  dom.hi = {6.5f, 4.5f};
  const sph::CellGrid<float, 2> grid(dom, 1.0f);
  std::mt19937 rng(5);
  std::vector<std::uint32_t> fluid(grid.cell_count()), boundary(grid.cell_count());
  for (auto& n : fluid) n = rng() % 5;
  for (auto& n : boundary) n = rng() % 3;
  const auto work = sph::distributed::pair_loop_work(grid, fluid, boundary);
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    const auto cc = grid.coords_of_linear(c);
    double all = 0, wet = 0;
    for (std::size_t k = 0; k < grid.cell_count(); ++k) {
      const auto ck = grid.coords_of_linear(k);
      if (std::abs(ck[0] - cc[0]) <= 1 && std::abs(ck[1] - cc[1]) <= 1) {
        all += fluid[k] + boundary[k];
        wet += fluid[k];
      }
    }
    const double expected = fluid[c] + boundary[c] == 0
                                ? 0.0
                                : fluid[c] * all + boundary[c] * wet + fluid[c] + boundary[c];
    REQUIRE(work[c] == expected);
  }
}

TEST_CASE("curve decomposition: bad input is refused by name") {
  using Dec = CurveDecomposition<double, 3>;
  const auto grid = grid_3d(false);
  std::vector<double> work(grid.cell_count(), 1.0);
  CHECK_THROWS_WITH_AS(Dec(grid, work, 0),
                       "sph: ranks = 0: must be in [1, 918] (at most one rank per cell)",
                       sph::invalid_argument);
  CHECK_THROWS_WITH_AS(Dec(grid, std::vector<double>(3, 1.0), 2),
                       "sph: cell_work size = 3: must be the grid's cell count",
                       sph::invalid_argument);
  work[5] = -1;
  CHECK_THROWS_WITH_AS(Dec(grid, work, 2), "sph: cell_work of cell 5 = -1: must be finite and >= 0",
                       sph::invalid_argument);
}

TEST_CASE("IdIndex: every id held is found at its index, every other id is absent") {
  std::mt19937 rng(7);
  // random ids, consecutive ones, and multiples of a power of two (which a hash that keeps the
  // low bits would pile into one slot)
  const std::vector<std::vector<std::uint32_t>> sets = {
      [&] {
        std::vector<std::uint32_t> v(5000);
        for (auto& id : v) id = std::uniform_int_distribution<std::uint32_t>(0, 1u << 30)(rng);
        return v;
      }(),
      [] {
        std::vector<std::uint32_t> v(3000);
        for (std::size_t k = 0; k < v.size(); ++k) v[k] = std::uint32_t(100000 + k);
        return v;
      }(),
      [] {
        std::vector<std::uint32_t> v(2048);
        for (std::size_t k = 0; k < v.size(); ++k) v[k] = std::uint32_t(k) << 16;
        return v;
      }(),
      {}};
  for (const auto& ids : sets) {
    std::map<std::uint32_t, std::uint32_t> brute;
    sph::distributed::IdIndex index;
    index.reset(ids.size());
    for (std::size_t k = 0; k < ids.size(); ++k) {
      if (brute.count(ids[k])) continue;  // held once
      brute[ids[k]] = std::uint32_t(k);
      index.insert(ids[k], std::uint32_t(k));
    }
    std::size_t wrong = 0;
    for (const auto& [id, k] : brute) wrong += index.find(id) == k ? 0 : 1;
    CHECK(wrong == 0);
    std::size_t found_absent = 0;
    for (int t = 0; t < 20000; ++t) {
      const auto id = std::uniform_int_distribution<std::uint32_t>(0, UINT32_MAX - 1)(rng);
      const bool held = brute.count(id) == 1;
      const auto k = index.find(id);
      found_absent += (held ? k != brute[id] : k != sph::distributed::IdIndex::absent) ? 1 : 0;
    }
    CHECK(found_absent == 0);
  }
  sph::distributed::IdIndex index;
  index.reset(1);
  CHECK_THROWS_WITH_AS(index.insert(UINT32_MAX, 0), doctest::Contains("id"), sph::invalid_argument);
  index.insert(3, 0);
  CHECK_THROWS_WITH_AS(index.insert(4, 1), doctest::Contains("at most what reset made room for"),
                       sph::invalid_argument);
  CHECK(index.find(3) == 0);
  CHECK(index.find(4) == sph::distributed::IdIndex::absent);
}
