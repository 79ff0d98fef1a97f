// Migration and halo exchange over MPI (run on 1 to 4 ranks): no particle is lost or doubled
// in any step of a moving set, each ends on the rank that owns its cell, and each rank's halo
// holds every particle within reach of its own, against a brute-force search of the whole set.
// Also the exchange between peers against the all-to-all, the halo routes' peers, the
// collective refusal of bad input (Communicator::agree) and exact reductions.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>
#include <span>
#include <sph/distributed/decomposition.hpp>
#include <sph/distributed/exchange.hpp>
#include <sph/distributed/mpi.hpp>
#include <sph/neighbour/cell_grid.hpp>
#include <string>
#include <vector>

namespace {

namespace dist = sph::distributed;

struct Record {
  std::uint32_t id;
  double x[3];
};

/// 12 x 8 x 5 cells of edge 1, periodic along axis 1.
sph::CellGrid<double, 3> test_grid() {
  sph::Domain<double, 3> dom;
  dom.lo = {0, 0, 0};
  dom.hi = {12.2, 8.2, 5.2};
  dom.periodic = {false, true, false};
  return sph::CellGrid<double, 3>(dom, 1.0);
}

/// The whole set, the same on every rank: a dense blob in one corner and a thin spread
/// elsewhere, so that balancing by work differs from balancing by volume.
std::vector<Record> whole_set(const sph::CellGrid<double, 3>& grid, std::size_t n) {
  std::mt19937 rng(2024);
  std::vector<Record> all(n);
  const auto& dom = grid.domain();
  for (std::size_t i = 0; i < n; ++i) {
    all[i].id = std::uint32_t(i);
    const bool blob = i % 3 != 0;
    for (int d = 0; d < 3; ++d) {
      const double lo = dom.lo[d],
                   hi = blob ? dom.lo[d] + 0.4 * (dom.hi[d] - dom.lo[d]) : dom.hi[d];
      all[i].x[d] = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
  }
  return all;
}

/// This rank's records of the whole set dealt out round-robin by id.
std::vector<Record> dealt_out(const dist::Communicator& comm, const std::vector<Record>& all) {
  std::vector<Record> local;
  for (const auto& r : all) {
    if (int(r.id % std::uint32_t(comm.size())) == comm.rank()) local.push_back(r);
  }
  return local;
}

std::size_t cell_of(const sph::CellGrid<double, 3>& grid, const Record& r) {
  return grid.linear(grid.coords([&](int d) { return r.x[d]; }));
}

/// Work per cell from every rank's records (the counts summed over ranks).
std::vector<double> work_of(const dist::Communicator& comm, const sph::CellGrid<double, 3>& grid,
                            std::span<const Record> local) {
  std::vector<std::uint32_t> fluid(grid.cell_count(), 0), none(grid.cell_count(), 0);
  for (const auto& r : local) ++fluid[cell_of(grid, r)];
  comm.sum_in_place(fluid);
  return dist::pair_loop_work(grid, fluid, none);
}

/// Every id of [0, n) is held by exactly one rank.
void check_each_held_once(const dist::Communicator& comm, std::span<const Record> local,
                          std::size_t n) {
  std::vector<std::uint32_t> held(n, 0);
  for (const auto& r : local) ++held[r.id];
  comm.sum_in_place(held);
  const auto wrong = std::count_if(held.begin(), held.end(), [](auto c) { return c != 1; });
  CHECK(wrong == 0);
  CHECK(comm.sum(std::uint64_t(local.size())) == n);
}

}  // namespace

TEST_CASE("migration: every particle on its cell's owner, none lost or doubled, in every step") {
  const dist::Communicator comm;
  const auto grid = test_grid();
  const std::size_t n = 4000;
  const auto all = whole_set(grid, n);
  auto local = dealt_out(comm, all);  // nothing is where it belongs
  std::mt19937 rng(99 + unsigned(comm.rank()));
  std::normal_distribution<double> step(0.0, 0.4);
  const auto& dom = grid.domain();
  for (int s = 0; s < 6; ++s) {
    const auto work = work_of(comm, grid, local);
    const dist::CurveDecomposition<double, 3> dec(grid, work, comm.size());
    dist::ExchangeVolume sent;
    local = dist::migrate<Record>(
        comm, dec, local, [&](const Record& r) { return cell_of(grid, r); }, &sent);
    INFO("step ", s, ", rank ", comm.rank());
    const auto misplaced = std::count_if(local.begin(), local.end(), [&](const Record& r) {
      return dec.owner(cell_of(grid, r)) != comm.rank();
    });
    CHECK(misplaced == 0);
    check_each_held_once(comm, local, n);
    CHECK(sent.bytes == sent.records * sizeof(Record));
    // the balance the cuts promise: at most the mean plus one cell's work
    const auto per_rank = dec.work_per_rank(work);
    double total = 0;
    for (double w : per_rank) total += w;
    const double largest_cell = *std::max_element(work.begin(), work.end());
    CHECK(per_rank[std::size_t(comm.rank())] <= total / comm.size() + largest_cell);
    // move: random walk, periodic along axis 1, kept inside the box along the others
    for (auto& r : local) {
      for (int d = 0; d < 3; ++d) {
        double y = r.x[d] + step(rng) + (d == 0 ? 1.0 : 0.0);  // a drift along x, as the dam break
        const double lo = dom.lo[d], hi = dom.hi[d];
        if (d == 1) {
          y = lo + std::fmod(std::fmod(y - lo, hi - lo) + (hi - lo), hi - lo);
        } else {
          y = std::clamp(y, lo, hi);
        }
        r.x[d] = y;
      }
    }
  }
}

TEST_CASE(
    "halo exchange: every particle within reach of an owned one arrives, and only those cells") {
  const dist::Communicator comm;
  const auto grid = test_grid();
  const std::size_t n = 3000;
  const auto all = whole_set(grid, n);
  const auto local = dealt_out(comm, all);
  const auto work = work_of(comm, grid, local);
  const dist::CurveDecomposition<double, 3> dec(grid, work, comm.size());
  auto cell = [&](const Record& r) { return cell_of(grid, r); };
  const auto owned = dist::migrate<Record>(comm, dec, local, cell);
  const auto halo = dist::exchange_halo<Record>(comm, dec, owned, cell);

  const auto halo_cells = dec.halo_cells(comm.rank());
  const std::set<std::size_t> halo_set(halo_cells.begin(), halo_cells.end());
  std::set<std::uint32_t> present;
  for (const auto& r : owned) present.insert(r.id);
  std::size_t outside = 0;
  for (const auto& r : halo) {
    present.insert(r.id);
    if (halo_set.count(cell(r)) == 0) ++outside;
  }
  CHECK(outside == 0);
  // exactly the particles of the halo cells arrive, each once
  const auto expected = std::count_if(
      all.begin(), all.end(), [&](const Record& r) { return halo_set.count(cell(r)) == 1; });
  CHECK(halo.size() == std::size_t(expected));
  CHECK(present.size() == owned.size() + halo.size());
  // brute force: every particle within the reach (1, the cell edge) of an owned one is present
  const double period = grid.domain().hi[1] - grid.domain().lo[1];
  std::size_t missing = 0, pairs = 0;
  for (const auto& a : owned) {
    for (const auto& b : all) {
      double r2 = 0;
      for (int d = 0; d < 3; ++d) {
        double dx = a.x[d] - b.x[d];
        if (d == 1) dx -= period * std::round(dx / period);
        r2 += dx * dx;
      }
      if (r2 >= 1.0) continue;
      ++pairs;
      if (present.count(b.id) == 0) ++missing;
    }
  }
  INFO("rank ", comm.rank(), " of ", comm.size(), ": ", owned.size(), " owned, ", halo.size(),
       " halo");
  CHECK(pairs > 0);
  CHECK(missing == 0);
  if (comm.size() == 1) CHECK(halo.empty());
}

namespace {
/// A record that says where it came from and went.
struct Routed {
  int from, to, k;
};
bool operator==(const Routed& a, const Routed& b) {
  return a.from == b.from && a.to == b.to && a.k == b.k;
}

/// The ids of records, in their order.
std::vector<std::uint32_t> ids_of(std::span<const Record> records) {
  std::vector<std::uint32_t> out;
  for (const auto& r : records) out.push_back(r.id);
  return out;
}
}  // namespace

TEST_CASE("exchange between peers: what the all-to-all gives, in its order, and refusals") {
  const dist::Communicator comm;
  const int me = comm.rank(), ranks = comm.size();
  // a ring: each rank sends to itself and to its two neighbours, a different count to each
  std::vector<int> peers;
  for (const int q : {(me + ranks - 1) % ranks, (me + 1) % ranks}) {
    if (q != me) peers.push_back(q);
  }
  std::sort(peers.begin(), peers.end());
  peers.erase(std::unique(peers.begin(), peers.end()), peers.end());
  std::vector<Routed> records;
  std::vector<std::size_t> offsets(std::size_t(ranks) + 1, 0);
  for (int q = 0; q < ranks; ++q) {
    const bool sent_to = q == me || std::count(peers.begin(), peers.end(), q) == 1;
    const int count = sent_to ? (me * 7 + q * 3) % 5 + 1 : 0;
    for (int k = 0; k < count; ++k) records.push_back({me, q, k});
    offsets[std::size_t(q) + 1] = records.size();
  }
  const auto between_peers = comm.exchange<Routed>(records, offsets, peers);
  const auto all_to_all = comm.exchange<Routed>(records, offsets);
  INFO("rank ", me, " of ", ranks);
  CHECK(between_peers.size() == all_to_all.size());
  CHECK(between_peers == all_to_all);
  CHECK(std::all_of(between_peers.begin(), between_peers.end(),
                    [&](const Routed& r) { return r.to == me; }));

  // refused on every rank before any message: peers out of order, and records to a non-peer
  if (ranks >= 3) {
    const std::vector<int> reversed(peers.rbegin(), peers.rend());
    CHECK_THROWS_WITH(comm.exchange<Routed>(records, offsets, reversed),
                      doctest::Contains("in increasing order"));
  }
  if (ranks >= 4) {
    std::vector<std::size_t> far(std::size_t(ranks) + 1, 0);
    const int opposite = (me + 2) % ranks;  // not next to this rank on the ring
    for (int q = opposite; q < ranks; ++q) far[std::size_t(q) + 1] = 1;
    const std::vector<Routed> one{{me, opposite, 0}};
    CHECK_THROWS_WITH(comm.exchange<Routed>(one, far, peers),
                      doctest::Contains(doctest::String(
                          ("is not a peer of rank " + std::to_string(me)).c_str())));
  }
}

TEST_CASE("halo routes: mutual peers; migration between them, or all-to-all past them") {
  const dist::Communicator comm;
  const auto grid = test_grid();
  const std::size_t n = 3000;
  const auto all = whole_set(grid, n);
  const auto work = work_of(comm, grid, dealt_out(comm, all));
  // a far read from one corner to the other (as mDBC's ghost nodes read): the owners of the
  // far corner's stencil send to the near corner's owner, which sends nothing back to them
  const std::vector<dist::FarRead> far_read{
      {std::uint32_t(grid.linear({0, 0, 0})), std::uint32_t(grid.linear({11, 7, 4}))}};
  const dist::CurveDecomposition<double, 3> dec(grid, work, comm.size(), far_read);
  const auto routes = dist::halo_routes(dec, comm.rank());
  auto cell = [&](const Record& r) { return cell_of(grid, r); };
  INFO("rank ", comm.rank(), " of ", comm.size());

  // mutual: every rank tells its peers, and hears from exactly its own peers
  std::vector<std::size_t> offsets(std::size_t(comm.size()) + 1, 0);
  std::vector<int> me_to_each;
  for (int q = 0, k = 0; q < comm.size(); ++q) {
    if (std::size_t(k) < routes.peers.size() && routes.peers[std::size_t(k)] == q) {
      me_to_each.push_back(comm.rank());
      ++k;
    }
    offsets[std::size_t(q) + 1] = me_to_each.size();
  }
  std::vector<int> heard_from;
  comm.exchange<int>(me_to_each, offsets, &heard_from);
  CHECK(heard_from == routes.peers);
  // a rank's peers are the other owners of its halo cells and the ranks that hold its cells,
  // and mutual; checked for every rank of this decomposition and of one in 12 pieces, where the
  // far read's corners are not next to each other
  const dist::CurveDecomposition<double, 3> twelve(grid, work, 12, far_read);
  for (const auto* d : {&dec, &twelve}) {
    std::vector<std::vector<int>> peers_of;
    for (int r = 0; r < d->ranks(); ++r) peers_of.push_back(dist::halo_routes(*d, r).peers);
    for (int r = 0; r < d->ranks(); ++r) {
      std::set<int> expected;
      for (const auto c : d->halo_cells(r)) expected.insert(d->owner(c));
      for (const auto c : d->cells_of(r)) {
        for (const int q : d->halo_destinations(c)) expected.insert(q);
      }
      expected.erase(r);
      INFO("rank ", r, " of a decomposition in ", d->ranks());
      CHECK(peers_of[std::size_t(r)] == std::vector<int>(expected.begin(), expected.end()));
      // the destinations of the rank's own cells, none stored for the others
      const auto routes_r = dist::halo_routes(*d, r);
      std::size_t wrong = 0, stored_elsewhere = 0;
      for (std::size_t c = 0; c < grid.cell_count(); ++c) {
        const auto to = routes_r.destinations(c);
        if (d->owner(c) != r) {
          stored_elsewhere += to.size();
        } else if (!std::ranges::equal(to, d->halo_destinations(c))) {
          ++wrong;
        }
      }
      CHECK(wrong == 0);
      CHECK(stored_elsewhere == 0);
      for (const int q : peers_of[std::size_t(r)]) {
        const auto& back = peers_of[std::size_t(q)];
        CHECK(std::count(back.begin(), back.end(), r) == 1);
      }
    }
  }

  const auto owned = dist::migrate<Record>(comm, dec, dealt_out(comm, all), cell);
  auto moved = [&](double by) {
    std::vector<Record> out(owned);
    for (auto& r : out) {
      r.x[0] = std::clamp(r.x[0] + by, grid.domain().lo[0], grid.domain().hi[0] - 1e-9);
    }
    return out;
  };
  // a small move goes to the cells next to a rank's own: between peers
  const auto near = moved(0.3);
  dist::ExchangeVolume volume;
  const auto near_peers = dist::migrate<Record>(comm, dec, routes, near, cell, &volume);
  CHECK(volume.ranks == routes.peers.size());
  CHECK(ids_of(near_peers) == ids_of(dist::migrate<Record>(comm, dec, near, cell)));
  check_each_held_once(comm, near_peers, n);
  // without peers every move to another rank is past them: all ranks go all-to-all
  dist::HaloRoutes no_peers = routes;
  no_peers.peers.clear();
  const auto far = moved(6.0);
  const auto far_fallback = dist::migrate<Record>(comm, dec, no_peers, far, cell, &volume);
  if (comm.size() > 1) CHECK(volume.ranks == std::size_t(comm.size() - 1));
  CHECK(ids_of(far_fallback) == ids_of(dist::migrate<Record>(comm, dec, far, cell)));
  check_each_held_once(comm, far_fallback, n);
}

TEST_CASE("Communicator: exact reductions, and bad input refused on every rank with one message") {
  const dist::Communicator comm;
  CHECK(comm.min(10.5 + comm.rank()) == 10.5);
  CHECK(comm.max(comm.rank()) == comm.size() - 1);
  CHECK(comm.sum(std::uint64_t(comm.rank() + 1)) ==
        std::uint64_t(comm.size() * (comm.size() + 1) / 2));
  // the last rank alone finds the input bad: every rank throws, with its message
  const int last = comm.size() - 1;
  std::string message;
  try {
    comm.agree([&] { sph::require(comm.rank() != last, "dx", 0.5, "must be <= 0.1"); });
  } catch (const dist::collective_error& e) {
    message = e.what();
  }
  CHECK(message == "sph: dx = 0.5: must be <= 0.1");
  // every rank finds it bad: the lowest rank's message
  message.clear();
  try {
    comm.agree([&] { sph::require(false, "rank", comm.rank(), "refused"); });
  } catch (const dist::collective_error& e) {
    message = e.what();
  }
  CHECK(message == "sph: rank = 0: refused");
  // nobody finds it bad: nothing is thrown
  CHECK_NOTHROW(comm.agree([] {}));
}
