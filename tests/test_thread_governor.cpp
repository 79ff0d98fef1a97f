/// The thread governor (core/thread_governor.hpp): fed measured step times, it moves to one
/// thread when the team is slower, stays on the team when the team is faster (probing ever more
/// rarely), ignores steps it is told are not comparable; a solver that adapts its threads
/// gives the same results, bit for bit, as one that does not; and one that does not adapt runs
/// on the whole team.
#include <doctest/doctest.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <sph/core/thread_governor.hpp>
#include <sph/sph.hpp>

#include "solver_test_support.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace {
using namespace sph_test;
using Governor = sph::detail::ThreadGovernor;

/// Runs the governor for steps steps, a step on the team taking team_time and on one thread
/// one_time; returns how many steps ran on one thread.
long run(Governor& g, long steps, double team_time, double one_time) {
  long on_one = 0;
  for (long k = 0; k < steps; ++k) {
    const bool one = g.threads() == 1;
    on_one += one ? 1 : 0;
    g.record(one ? one_time : team_time, true);
  }
  return on_one;
}

TEST_CASE("thread governor: a busy machine moves the solver to one thread") {
  Governor g(2);
  CHECK(g.threads() == 2);
  // beside a busy process: the team 6 times slower than one thread (issue 14's measurement)
  run(g, Governor::first_interval + Governor::window, 6.0, 1.0);
  CHECK(g.threads() == 1);
  // and it stays there: later probes of the team fail, so nearly every step is on one thread
  const long steps = 20000;
  const long on_one = run(g, steps, 6.0, 1.0);
  CHECK(double(on_one) / double(steps) > 0.98);
}

TEST_CASE("thread governor: on a quiet machine the team stays, probes become rare") {
  Governor g(2);
  const long steps = 20000;
  const long on_one = run(g, steps, 0.55, 1.0);  // the team 1.8 times faster
  CHECK(g.threads() == 2);
  // probes of one thread: window steps every interval, the interval doubling to max_interval
  CHECK(double(on_one) / double(steps) < 0.005);
  CHECK(on_one > 0);  // it did look
}

TEST_CASE("thread governor: the load changing during a run is followed both ways") {
  Governor g(2);
  run(g, 5000, 0.55, 1.0);
  CHECK(g.threads() == 2);
  run(g, 5000, 6.0, 1.0);  // another program starts
  CHECK(g.threads() == 1);
  run(g, 5000, 0.55, 1.0);  // and ends
  CHECK(g.threads() == 2);
}

TEST_CASE("thread governor: steps that are not comparable are not counted; one thread is final") {
  Governor g(2);
  for (int k = 0; k < 1000; ++k) g.record(g.threads() == 1 ? 1.0 : 6.0, false);
  CHECK(g.threads() == 2);
  Governor single(1);
  run(single, 1000, 6.0, 1.0);
  CHECK(single.threads() == 1);
  CHECK(single.team() == 1);
}

TEST_CASE("thread governor: a solver that adapts its threads gives the same results") {
  using S = double;
  using Sol = SolverOf<S, 2, sph::ArtificialViscosity<S>, sph::MlsFilter, sph::Symplectic<S, 2>,
                       sph::Xsph<S>>;
  const Numbers<S> n;
  sph::InitialParticles<S, 2> init;
  init.fluid = sph::fill_box(sph::Box<S, 2>{{0.02, 0.02}, {0.2, 0.3}}, n.dx);
  init.boundary = sph::tank_walls(sph::Box<S, 2>{{0, 0}, {0.6, 0.5}}, n.dx, 3, true);
  auto par = parameters<S, 2>(n, -0.1, 0.8, 9.81);
  auto make = [&](bool adapt) {
    par.adapt_threads = adapt;
    return Sol(components<Sol>(n, artificial(n), sph::MlsFilter(10), sph::Xsph<S>(0.5)), par, init);
  };
  Sol adapting = make(true), fixed = make(false);
  for (int k = 0; k < 150; ++k) {
    REQUIRE(!adapting.step());
    REQUIRE(!fixed.step());
  }
  bool same = adapting.time() == fixed.time();
  for (std::size_t i = 0; same && i < adapting.size(); ++i) {
    same = adapting.position(i) == fixed.position(i) && adapting.density(i) == fixed.density(i);
  }
  CHECK(same);
}

/// An integrator that evaluates the rates once, moves nothing, and records the OpenMP team size
/// a parallel loop of its step would get.
struct TeamProbe {
  static constexpr int evaluations_per_step = 1;
  int* seen = nullptr;
  template <class Sys>
  double step(Sys& sys) {
    sys.evaluate_rates();
    *seen = sph::detail::available_threads();
    return sys.time_step();
  }
  void reorder(std::span<const std::uint32_t>) {}
  std::size_t storage_bytes() const { return 0; }
};

// SolverParameters::adapt_threads = false promises the full team; up to 2026-12-24 it ran every
// step on one thread.
TEST_CASE("thread governor: a solver that does not adapt its threads runs on the whole team") {
#ifdef _OPENMP
  using S = double;
  using Sol = SolverOf<S, 2, sph::ArtificialViscosity<S>, sph::NoDensityTreatment, TeamProbe>;
  const Numbers<S> n;
  sph::InitialParticles<S, 2> init;
  init.fluid = sph::fill_box(sph::Box<S, 2>{{0.02, 0.02}, {0.2, 0.3}}, n.dx);
  init.boundary = sph::tank_walls(sph::Box<S, 2>{{0, 0}, {0.6, 0.5}}, n.dx, 3, true);
  auto par = parameters<S, 2>(n, -0.1, 0.8, 9.81);
  const int team_before = omp_get_max_threads();
  omp_set_num_threads(2);
  for (const bool adapt : {false, true}) {
    CAPTURE(adapt);
    par.adapt_threads = adapt;
    int seen = 0;
    auto c = components<Sol>(n, artificial(n));
    c.integrator.seen = &seen;
    Sol s(c, par, init);
    REQUIRE(!s.step());
    CHECK(seen == 2);  // adapting, the governor starts on the team
    CHECK(omp_get_max_threads() == 2);
  }
  omp_set_num_threads(team_before);
#endif
}

}  // namespace
