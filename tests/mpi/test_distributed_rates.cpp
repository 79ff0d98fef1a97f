// The decomposition's promise, checked bit for bit: a rank that holds its own particles and its
// halo (moved there by migrate and exchange_halo) and runs the solver's rate passes on them
// gets, for each of its own particles, exactly the density rate and acceleration one process
// computes for the whole set, on any number of ranks. The sums visit the same candidates in the
// same order, because both sets are sorted by cell from the same order (construction id).
// Passes that read a quantity another pass computed for the neighbours (the SPS stress, mDBC's
// ghost-node densities) need a second halo exchange in between; they are not covered here.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstdint>
#include <random>
#include <set>
#include <sph/distributed/decomposition.hpp>
#include <sph/distributed/exchange.hpp>
#include <sph/distributed/mpi.hpp>
#include <sph/sph.hpp>
#include <vector>

#include "../solver_test_support.hpp"
#include "tank_scene.hpp"

namespace {

namespace dist = sph::distributed;
using sph_test::Vec;

template <class S>
struct Record {
  std::uint32_t id;  ///< construction index in the whole set: boundary first, then fluid
  S x[3], v[3], rho;
};

template <class Sol>
void check_rates_bitwise(const typename Sol::ComponentsType& components) {
  using S = typename Sol::scalar_type;
  const sph_test::SingleThread one_thread;
  const dist::Communicator comm;
  const sph_test::Numbers<S> n;
  const Vec<S, 3> hi(S(0.5), S(0.2), S(0.3));
  auto p = sph_test::parameters<S, 3>(n, S(0), S(1), S(9.81));
  p.domain.hi = hi;
  const auto init = sph_mpi_test::perturbed_tank(n, hi);
  const std::size_t nb = init.boundary.size(), total = nb + init.fluid.size();

  // one process, the whole set
  Sol whole(components, p, init);
  whole.evaluate_rates();
  std::vector<S> drho(total), a[3];
  for (auto& c : a) c.resize(total);
  for (std::size_t i = 0; i < whole.size(); ++i) {
    const auto id = whole.id(i);
    drho[id] = whole.density_rate(i);
    const auto ai = whole.acceleration(i);
    for (int d = 0; d < 3; ++d) a[d][id] = ai[d];
  }

  // the same set dealt out round-robin, migrated to its owners, and the halo gathered
  const sph::CellGrid<S, 3> grid(p.domain, whole.reach());
  std::vector<Record<S>> local;
  for (std::size_t k = 0; k < total; ++k) {
    if (int(k % std::size_t(comm.size())) != comm.rank()) continue;
    const bool wall = k < nb;
    Record<S> r{
        std::uint32_t(k), {}, {}, wall ? init.boundary_density[k] : init.fluid_density[k - nb]};
    for (int d = 0; d < 3; ++d) {
      r.x[d] = wall ? init.boundary[k][d] : init.fluid[k - nb][d];
      r.v[d] = wall ? S(0) : init.fluid_velocity[k - nb][d];
    }
    local.push_back(r);
  }
  auto cell = [&](const Record<S>& r) {
    return grid.linear(grid.coords([&](int d) { return r.x[d]; }));
  };
  std::vector<std::uint32_t> fluid_cells(grid.cell_count(), 0), wall_cells(grid.cell_count(), 0);
  for (const auto& r : local) ++(r.id < nb ? wall_cells : fluid_cells)[cell(r)];
  comm.sum_in_place(fluid_cells);
  comm.sum_in_place(wall_cells);
  const dist::CurveDecomposition<S, 3> dec(
      grid, dist::pair_loop_work(grid, fluid_cells, wall_cells), comm.size());
  const auto owned = dist::migrate<Record<S>>(comm, dec, local, cell);
  auto present = dist::exchange_halo<Record<S>>(comm, dec, owned, cell);
  present.insert(present.end(), owned.begin(), owned.end());
  std::sort(present.begin(), present.end(),
            [](const auto& x, const auto& y) { return x.id < y.id; });

  sph::InitialParticles<S, 3> mine;
  std::vector<std::uint32_t> global_id;  // of each of mine, in construction order
  for (const auto& r : present) {
    const Vec<S, 3> x(r.x[0], r.x[1], r.x[2]);
    if (r.id < nb) {
      mine.boundary.push_back(x);
      mine.boundary_density.push_back(r.rho);
    } else {
      mine.fluid.push_back(x);
      mine.fluid_velocity.push_back(Vec<S, 3>(r.v[0], r.v[1], r.v[2]));
      mine.fluid_density.push_back(r.rho);
    }
    global_id.push_back(r.id);
  }
  REQUIRE_FALSE(mine.fluid.empty());
  Sol part(components, p, mine);
  part.evaluate_rates();
  std::set<std::uint32_t> own_ids;
  for (const auto& r : owned) own_ids.insert(r.id);
  std::size_t compared = 0, differ = 0;
  for (std::size_t i = 0; i < part.size(); ++i) {
    const auto id = global_id[part.id(i)];
    if (own_ids.count(id) == 0) continue;
    ++compared;
    const auto ai = part.acceleration(i);
    bool same = part.density_rate(i) == drho[id];
    for (int d = 0; d < 3; ++d) same = same && ai[d] == a[d][id];
    if (!same) ++differ;
  }
  INFO("rank ", comm.rank(), " of ", comm.size(), ": ", owned.size(), " owned, ",
       present.size() - owned.size(), " halo");
  CHECK(compared == owned.size());
  CHECK(differ == 0);
  CHECK(comm.sum(std::uint64_t(compared)) == total);
}

}  // namespace

TEST_CASE("distributed rates: bit for bit those of one process (float, artificial, delta-SPH)") {
  using S = float;
  using Sol = sph_test::SolverOf<S, 3, sph::ArtificialViscosity<S>, sph::DeltaSph<S>>;
  const sph_test::Numbers<S> n;
  check_rates_bitwise<Sol>(sph_test::components<Sol>(
      n, sph_test::artificial(n),
      sph::DeltaSph<S>(
          {.delta = S(0.1), .h = n.h, .c0 = n.c0, .rho0 = S(sph_test::rho0), .g = S(9.81)})));
}

TEST_CASE("distributed rates: bit for bit those of one process (double, laminar, XSPH)") {
  using S = double;
  using Sol = sph_test::SolverOf<S, 3, sph::LaminarViscosity<S>, sph::NoDensityTreatment,
                                 sph::Symplectic<S, 3>, sph::Xsph<S>>;
  const sph_test::Numbers<S> n;
  check_rates_bitwise<Sol>(sph_test::components<Sol>(
      n, sph_test::laminar(n), sph::NoDensityTreatment{}, sph::Xsph<S>(S(0.5))));
}
