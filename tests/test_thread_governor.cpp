/// The thread governor (core/thread_governor.hpp): fed measured step times, it moves to one
/// thread when the team is slower, also when only by 14 % under noisy step times, stays on the
/// team when the team is faster (probing ever more rarely), ignores steps it is told are not
/// comparable; and a solver that adapts its threads gives the same results, bit for bit, as one
/// that does not.
#include <doctest/doctest.h>

#include <cstdint>
#include <random>
#include <sph/core/thread_governor.hpp>
#include <sph/sph.hpp>

#include "solver_test_support.hpp"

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

/// Runs the governor for steps steps as run() does, each step time scaled by a factor drawn
/// uniformly from [1 - noise, 1 + noise] by a Mersenne twister seeded with seed (its output is
/// the same on every platform); returns the run's time over that of the faster choice alone.
double noisy_run_cost(long steps, double team_time, double one_time, double noise,
                      std::uint32_t seed) {
  Governor g(2);
  std::mt19937 draw(seed);
  double total = 0;
  for (long k = 0; k < steps; ++k) {
    const double u = double(draw()) / 4294967296.0;  // [0, 1)
    const double t = (g.threads() == 1 ? one_time : team_time) * (1 + noise * (2 * u - 1));
    total += t;
    g.record(t, true);
  }
  return total / (double(steps) * std::min(team_time, one_time));
}

/// The largest noisy_run_cost over seeds 1 to 100.
double worst_noisy_run_cost(long steps, double team_time, double noise) {
  double worst = 0;
  for (std::uint32_t seed = 1; seed <= 100; ++seed)
    worst = std::max(worst, noisy_run_cost(steps, team_time, 1.0, noise, seed));
  return worst;
}

TEST_CASE("thread governor: a busy machine moves the solver to one thread") {
  Governor g(2);
  CHECK(g.threads() == 2);
  // beside a busy process: the team 6 times slower than one thread (issue 14's measurement)
  run(g, Governor::first_interval + Governor::first_window, 6.0, 1.0);
  CHECK(g.threads() == 1);
  // and it stays there: later probes of the team fail, so nearly every step is on one thread
  const long steps = 20000;
  const long on_one = run(g, steps, 6.0, 1.0);
  CHECK(double(on_one) / double(steps) > 0.98);
}

TEST_CASE(
    "thread governor: a team only 14 % slower, under noise, costs little against one thread") {
  // bench/contention.sh on 2 cores beside one busy process (performance.md): the team took 1.14
  // times as long per step as one thread. With step times scattered by +-15 %, over the 600
  // steps of that script and in each of 100 noise sequences, the run may take at most 6 % longer
  // than one thread alone (its first 64 steps on the team cost 1.5 %); the governor with one
  // 3-step probe per interval and a 10 % threshold took up to 14 % longer.
  CHECK(worst_noisy_run_cost(600, 1.14, 0.15) < 1.06);
  CHECK(worst_noisy_run_cost(5000, 1.14, 0.15) < 1.01);
}

TEST_CASE("thread governor: under the same noise a faster team is kept") {
  // the team 1.8 times faster, and only 1.1 times faster (a small scene): the probes of one
  // thread cost under 1 %
  CHECK(worst_noisy_run_cost(5000, 0.55, 0.15) < 1.01);
  CHECK(worst_noisy_run_cost(5000, 0.9, 0.15) < 1.01);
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

}  // namespace
