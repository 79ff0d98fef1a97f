/// The thread governor (core/thread_governor.hpp): fed measured step times, it moves to one
/// thread when the team is slower, stays on the team when the team is faster (probing ever more
/// rarely), decides by means that hold the slow steps of a heavy-tailed team, ignores steps it is
/// told are not comparable; a solver that adapts its threads
/// gives the same results, bit for bit, as one that does not; and one that does not adapt runs
/// on the whole team.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <random>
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
const sph::detail::ThreadGovernorSettings defaults;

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

/// Step times as measured beside one busy program on 2 cores (docs/performance.md, "Why the
/// governor fails here"): one thread keeps its speed (19.7 ms +- 3 %), while the team's steps
/// are mostly fast (16 ms +- 5 %) but a fraction tail_share of them waits out scheduler time
/// slices and takes 50-200 ms. Deterministic for a seed (uniform numbers from the raw output of
/// std::mt19937_64, whose sequence the standard fixes).
struct HeavyTailedTeam {
  double tail_share;
  std::mt19937_64 bits;
  double uniform() { return double(bits() >> 11) * 0x1.0p-53; }
  double step(bool one) {
    if (one) return 19.7e-3 * (1 + 0.03 * (2 * uniform() - 1));
    if (uniform() < tail_share) return 50e-3 + 150e-3 * uniform();
    return 16e-3 * (1 + 0.05 * (2 * uniform() - 1));
  }
  /// The mean step time of the team, from the distribution.
  double team_mean() const { return (1 - tail_share) * 16e-3 + tail_share * 125e-3; }
};

/// Over seeds seeds of the heavy-tailed team, the mean step time of steps governed steps over
/// that of the better choice: the mean of these ratios and the largest.
struct OverBest {
  double mean = 0, worst = 0;
};
OverBest over_best(double tail_share, long steps, int seeds) {
  OverBest r;
  for (int seed = 0; seed < seeds; ++seed) {
    HeavyTailedTeam times{tail_share, std::mt19937_64(std::uint64_t(seed))};
    Governor g(2);
    double total = 0;
    for (long k = 0; k < steps; ++k) {
      const double t = times.step(g.threads() == 1);
      total += t;
      g.record(t, true);
    }
    const double ratio = total / double(steps) / std::min(times.team_mean(), 19.7e-3);
    r.mean += ratio / seeds;
    r.worst = std::max(r.worst, ratio);
  }
  return r;
}

TEST_CASE("thread governor: a busy machine moves the solver to one thread") {
  Governor g(2);
  CHECK(g.threads() == 2);
  // beside a busy process: the team 6 times slower than one thread (issue 14's measurement)
  run(g, defaults.first_interval + defaults.probe_steps, 6.0, 1.0);
  CHECK(g.threads() == 1);
  // and it stays there: later probes of the team stop early, so nearly every step is on one
  const long steps = 20000;
  const long on_one = run(g, steps, 6.0, 1.0);
  CHECK(double(on_one) / double(steps) > 0.99);
}

TEST_CASE("thread governor: on a quiet machine the team stays, probes become rare") {
  Governor g(2);
  const long steps = 20000;
  const long on_one = run(g, steps, 0.55, 1.0);  // the team 1.8 times faster
  CHECK(g.threads() == 2);
  // probes of one thread stop after early_steps, every interval, the interval doubling
  CHECK(double(on_one) / double(steps) < 0.005);
  CHECK(on_one > 0);  // it did look
}

// The team's mean is 1.2 times one thread's, its median 0.81 times: a governor that compares
// a few steps (as the 3-step probes up to 2026-12-24 did) stays on the team, 19 % slower than
// one thread. Governed, a run of 20000 steps must be within 1 % of one thread alone on average
// over 200 seeds, and within 6 % for every seed (a probe decides on 48 steps, so a run can keep
// the wrong choice for a while when the two are within the 5 % switch margin).
TEST_CASE("thread governor: a team with a fast median but a slow mean moves to one thread") {
  const OverBest r = over_best(0.07, 20000, 200);
  CHECK(r.mean < 1.01);
  CHECK(r.worst < 1.06);
}

// The same tail, rarer: the team's mean is 0.92 times one thread's, so it is the better choice;
// governed, the run must be as close to the team alone.
TEST_CASE("thread governor: a team with a heavy tail but a faster mean stays on the team") {
  const OverBest r = over_best(0.02, 20000, 200);
  CHECK(r.mean < 1.01);
  CHECK(r.worst < 1.06);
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

TEST_CASE("thread governor: settings out of range are refused, naming the setting") {
  auto with = [](auto change) {
    sph::detail::ThreadGovernorSettings s;
    change(s);
    return s;
  };
  using S = sph::detail::ThreadGovernorSettings;
  CHECK_THROWS_WITH(Governor(2, with([](S& s) { s.early_steps = 0; })),
                    doctest::Contains("early_steps = 0"));
  CHECK_THROWS_WITH(Governor(2, with([](S& s) { s.probe_steps = 3; })),
                    doctest::Contains("probe_steps = 3: >= early_steps"));
  CHECK_THROWS_WITH(Governor(2, with([](S& s) { s.reference_block = 0; })),
                    doctest::Contains("reference_block = 0"));
  CHECK_THROWS_WITH(Governor(2, with([](S& s) { s.max_interval = 10; })),
                    doctest::Contains("first_interval = 64: >= 1 and <= max_interval"));
  CHECK_THROWS_WITH(Governor(2, with([](S& s) { s.switch_ratio = 1.5; })),
                    doctest::Contains("switch_ratio = 1.5"));
  CHECK_NOTHROW(Governor(2, with([](S&) {})));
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
  long* steps_on_one = nullptr;  // if set, counts the steps that saw one thread
  template <class Sys>
  double step(Sys& sys) {
    sys.evaluate_rates();
    *seen = sph::detail::available_threads();
    if (steps_on_one && *seen == 1) ++*steps_on_one;
    return sys.time_step();
  }
  void reorder(std::span<const std::uint32_t>) {}
  std::size_t storage_bytes() const { return 0; }
};

// SolverParameters::adapt_threads = false promises the full team (up to 2026-12-24 it ran every
// step on one thread); counters().single_thread_steps counts the steps that ran on one thread of
// the team: none without adapt_threads, and with it on a quiet machine the governor's probes of
// one thread (at least early_steps after first_interval steps).
TEST_CASE("thread governor: the solver's steps run on the team, those on one thread are counted") {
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
    long on_one = 0;
    auto c = components<Sol>(n, artificial(n));
    c.integrator.seen = &seen;
    c.integrator.steps_on_one = &on_one;
    Sol s(c, par, init);
    REQUIRE(!s.step());
    CHECK(seen == 2);  // adapting, the governor starts on the team
    CHECK(omp_get_max_threads() == 2);
    for (int k = 1; k < 2 * int(defaults.first_interval); ++k) REQUIRE(!s.step());
    CHECK(s.counters().single_thread_steps == on_one);
    if (adapt) {
      CHECK(on_one >= defaults.early_steps);
    } else {
      CHECK(on_one == 0);
    }
  }
  omp_set_num_threads(team_before);
#endif
}

}  // namespace
