/// Unit tests of sph::Solver's stability monitor: each check with its diagnosis, a failed
/// solver staying failed, the removal of failed particles under max_excluded, and a quiet scene
/// that raises nothing.
#include <doctest/doctest.h>

#include <cmath>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "solver_test_support.hpp"

namespace {

using namespace sph_test;  // the shared solver scenes and helpers

/// A 2D solver over the given fluid particles (rest density, zero velocity unless given).
Sol2 monitor_solver(std::vector<Vec<S2, 2>> fluid, std::vector<Vec<S2, 2>> vel = {},
                    double min_dt = 1e-8, double min_distance_fraction = 0) {
  const Numbers<S2> n;
  sph::InitialParticles<S2, 2> init;
  init.fluid = std::move(fluid);
  init.fluid_velocity = std::move(vel);
  auto par = parameters<S2, 2>(n, 0.0, 1.0);
  par.monitor.min_time_step = min_dt;
  par.monitor.min_distance_fraction = min_distance_fraction;
  return Sol2(components<Sol2>(n, artificial(n)), par, init);
}

std::size_t index_of_id(const Sol2& s, std::uint32_t id) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.id(i) == id) return i;
  }
  return s.size();
}

/// A failed solver stays failed: step() returns the same diagnosis and advances nothing.
template <class Sol>
void check_stays_failed(Sol& s, const sph::Diagnosis& d) {
  const double t = s.time();
  const long steps = s.counters().steps, evals = s.counters().evaluations;
  const auto x0 = s.position(s.boundary_count());
  const auto again = s.step();
  REQUIRE(again);
  CHECK(again->check == d.check);
  CHECK(again->particle == d.particle);
  CHECK(again->time == d.time);
  CHECK(again->step == d.step);
  CHECK((again->value == d.value || (std::isnan(again->value) && std::isnan(d.value))));
  CHECK(s.time() == t);
  CHECK(s.counters().steps == steps);
  CHECK(s.counters().evaluations == evals);
  CHECK(s.position(s.boundary_count()) == x0);
  REQUIRE(s.failure());
  CHECK(s.failure()->check == d.check);
}

void check_reported(const Sol2& s, const sph::Diagnosis& d) {
  CHECK(d.time == s.time());
  CHECK(d.time > 0);
  CHECK(d.step == s.counters().steps);
  CHECK(d.particle < s.size());
  CHECK(!d.quantity.empty());
  const std::string msg = d.message();
  INFO(msg);
  CHECK(msg.find(sph::to_string(d.check)) != std::string::npos);
  CHECK(msg.find(d.quantity) != std::string::npos);
  CHECK(msg.find("particle " + std::to_string(d.particle)) != std::string::npos);
  // where the particle was and how fast it moved, as the solver holds them after the step
  REQUIRE(d.dimension == 2);
  const std::size_t i = index_of_id(s, d.particle);
  REQUIRE(i < s.size());
  for (int k = 0; k < 2; ++k) {
    CHECK(d.position[std::size_t(k)] == double(s.position(i)[k]));
    CHECK(d.velocity[std::size_t(k)] == double(s.velocity(i)[k]));
  }
  CHECK(msg.find("; at x = (") != std::string::npos);
  CHECK(msg.find(" m, v = (") != std::string::npos);
}

}  // namespace

TEST_CASE("monitor: a water column with far too small c0 and courant = 1 is caught") {
  SingleThread one;
  // 2D column 0.2 x 0.4 m in a tank; c0 = 0.5 m/s instead of 10 sqrt(g H) = 20 m/s: the Tait
  // pressure scale B = rho0 c0^2 / 7 = 36 Pa cannot hold a 0.4 m column (rho0 g H = 3.9 kPa),
  // the fluid compresses by far more than the 30% band within the first time steps.
  using S = double;
  Numbers<S> n;
  n.dx = 0.02;
  n.h = 1.3 * n.dx;
  n.c0 = 0.5;
  sph::InitialParticles<S, 2> init;
  init.fluid = sph::fill_box(sph::Box<S, 2>{{0, 0}, {0.2, 0.4}}, n.dx);
  init.boundary = sph::tank_walls(sph::Box<S, 2>{{0, 0}, {0.8, 0.6}}, n.dx, 2, true);
  auto par = parameters<S, 2>(n, -0.1, 1.0, 9.81);
  par.courant = 1.0;
  Sol2 s(components<Sol2>(n, artificial(n)), par, init);
  std::optional<sph::Diagnosis> fail;
  for (int k = 0; k < 200 && !fail; ++k) fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::density_out_of_band);
  const std::size_t i = index_of_id(s, fail->particle);
  REQUIRE(i < s.size());
  CHECK(s.is_fluid(i));
  CHECK(fail->value == s.density(i));
  CHECK(std::abs(fail->value / rho0 - 1) > 0.3);
  check_stays_failed(s, *fail);
}

TEST_CASE("monitor: a fluid particle shot out of the domain -> left_domain") {
  SingleThread one;
  // domain [0, 1]^2; at 1e4 m/s the neighbour-search limit sets dt = 0.45 skin / |v| =
  // 7.0e-8 s (skin = 0.12 h), which carries the particle 7.0e-4 m, from x = 0.9999 past hi = 1.
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.9999, 0.5}, {0.5, 0.8}};
  std::vector<Vec<S2, 2>> vel{{0, 0}, {1e4, 0}, {0, 0}};
  auto s = monitor_solver(fluid, vel);
  const auto fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::left_domain);
  CHECK(fail->particle == 1);  // the id given at construction (no boundary particles)
  CHECK(fail->quantity == "position along axis 0");
  CHECK(fail->value > 1.0);
  CHECK(fail->value == s.position(index_of_id(s, 1))[0]);
  check_stays_failed(s, *fail);
}

/// Index of the particle with the given id, or s.size().
template <class Sol>
std::size_t index_of(const Sol& s, std::uint32_t id) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s.id(i) == id) return i;
  }
  return s.size();
}

/// The scene of the left_domain test with removals allowed: the shot particle goes, the run goes
/// on. With Verlet the removed particle's v^{n-1} must go with it: otherwise the resting
/// particle after it would inherit its 1e4 m/s.
template <class Sol>
void removes_failed_particles() {
  SingleThread one;
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.9999, 0.5}, {0.5, 0.8}, {0.8, 0.2}};
  std::vector<Vec<S2, 2>> vel{{0, 0}, {1e4, 0}, {0, 0}, {0, 0}};
  const Numbers<S2> n;
  sph::InitialParticles<S2, 2> init;
  init.fluid = fluid;
  init.fluid_velocity = vel;
  auto par = parameters<S2, 2>(n, 0.0, 1.0);
  par.monitor.max_excluded = 2;
  Sol s(components<Sol>(n, artificial(n)), par, init);
  REQUIRE(!s.step());
  REQUIRE(s.exclusions().size() == 1);
  const sph::Exclusion& e = s.exclusions()[0];
  CHECK(e.check == sph::FailureCheck::left_domain);
  CHECK(e.particle == 1);
  CHECK(e.value > 1.0);
  CHECK(e.time == s.time());
  CHECK(e.step == 1);
  CHECK(s.fluid_count() == 3);
  CHECK(index_of(s, 1) == s.size());  // gone
  for (int k = 0; k < 3; ++k) REQUIRE(!s.step());
  for (std::uint32_t id : {0u, 2u, 3u}) {
    const std::size_t i = index_of(s, id);
    REQUIRE(i < s.size());
    CHECK(s.position(i) == fluid[id]);  // at rest, alone: untouched
  }
  // Verlet would overwrite a poked density with rho^{n-1} + 2 dt drho/dt: the rest is
  // checked with the one-step schemes.
  using Integ = std::remove_cvref_t<decltype(s.components().integrator)>;
  if constexpr (std::is_same_v<Integ, sph::Verlet<S2, 2>>) return;
  // A density out of band: removed too, the second and last removal allowed.
  s.rho()[index_of(s, 2)] = 3 * rho0;
  REQUIRE(!s.step());
  REQUIRE(s.exclusions().size() == 2);
  CHECK(s.exclusions()[1].check == sph::FailureCheck::density_out_of_band);
  CHECK(s.exclusions()[1].particle == 2);
  CHECK(s.exclusions()[1].value == 3 * rho0);
  CHECK(s.fluid_count() == 2);
  // A third failure is beyond max_excluded: it stops the run with its diagnosis.
  s.rho()[index_of(s, 3)] = 3 * rho0;
  const auto fail = s.step();
  REQUIRE(fail);
  CHECK(fail->check == sph::FailureCheck::density_out_of_band);
  CHECK(fail->particle == 3);
  CHECK(s.exclusions().size() == 2);
  CHECK(s.fluid_count() == 2);
}

TEST_CASE("monitor: with max_excluded a particle out of the domain or the band is removed") {
  SUBCASE("symplectic") { removes_failed_particles<Sol2>(); }
  SUBCASE("Verlet (history per particle)") {
    removes_failed_particles<SolverOf<S2, 2, sph::ArtificialViscosity<S2>, sph::NoDensityTreatment,
                                      sph::Verlet<S2, 2>>>();
  }
}

TEST_CASE("monitor: fluid that flies over an open tank's walls is removed as spilled") {
  SingleThread one;
  // The walls' footprint is x in [0.1, 0.9] and their top y = 0.5, the domain [0, 1]^2; no
  // particle is removed otherwise (max_excluded = 0). Particle 1 crosses x = 0.9 above the top
  // within the first step (at 1e4 m/s it moves 7e-4 m per step, as in the left_domain test):
  // spilled. Particle 2 crosses it below the top: not spilled, it goes on until it leaves the
  // domain at x = 1, which fails as ever.
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.8999, 0.7}, {0.5, 0.8}, {0.8998, 0.3}};
  std::vector<Vec<S2, 2>> vel{{0, 0}, {1e4, 0}, {0, 0}, {10, 0}};
  const Numbers<S2> n;
  sph::InitialParticles<S2, 2> init;
  init.fluid = fluid;
  init.fluid_velocity = vel;
  auto par = parameters<S2, 2>(n, 0.0, 1.0);
  par.monitor.spill_lo[0] = 0.1;
  par.monitor.spill_hi[0] = 0.9;
  par.monitor.spill_height = 0.5;
  Sol2 s(components<Sol2>(n, artificial(n)), par, init);
  REQUIRE(!s.step());
  REQUIRE(s.exclusions().size() == 1);
  const sph::Exclusion& e = s.exclusions()[0];
  CHECK(e.check == sph::FailureCheck::spilled);
  CHECK(e.particle == 1);
  CHECK(e.value == doctest::Approx(0.7).epsilon(1e-6));  // the height it spilled at
  CHECK(e.step == 1);
  CHECK(s.fluid_count() == 3);
  CHECK(index_of(s, 1) == s.size());
  // particle 3, below the top, is past x = 0.9 within some steps and stays in the run
  std::optional<sph::Diagnosis> fail;
  bool seen_outside = false;
  while (!fail && s.time() < 0.02) {
    fail = s.step();
    const std::size_t i = index_of(s, 3);
    if (i < s.size() && s.position(i)[0] > 0.9) seen_outside = true;
  }
  CHECK(seen_outside);
  REQUIRE(fail);
  CHECK(fail->check == sph::FailureCheck::left_domain);
  CHECK(fail->particle == 3);
  CHECK(s.exclusions().size() == 1);
}

TEST_CASE("monitor: spills do not count against max_excluded, and the last fluid stays") {
  SingleThread one;
  const Numbers<S2> n;
  auto par = parameters<S2, 2>(n, 0.0, 1.0);
  par.monitor.spill_hi[0] = 0.9;
  par.monitor.spill_height = 0.5;
  par.monitor.max_excluded = 1;
  SUBCASE("a spill and a removal under max_excluded = 1") {
    sph::InitialParticles<S2, 2> init;
    init.fluid = {{0.2, 0.2}, {0.8999, 0.7}, {0.5, 0.8}, {0.8, 0.2}};
    init.fluid_velocity = {{0, 0}, {1e4, 0}, {0, 0}, {0, 0}};
    Sol2 s(components<Sol2>(n, artificial(n)), par, init);
    REQUIRE(!s.step());
    REQUIRE(s.exclusions().size() == 1);
    CHECK(s.exclusions()[0].check == sph::FailureCheck::spilled);
    s.rho()[index_of(s, 2)] = 3 * rho0;  // the one removal allowed
    REQUIRE(!s.step());
    REQUIRE(s.exclusions().size() == 2);
    CHECK(s.exclusions()[1].check == sph::FailureCheck::density_out_of_band);
    s.rho()[index_of(s, 3)] = 3 * rho0;  // one more: beyond max_excluded
    const auto fail = s.step();
    REQUIRE(fail);
    CHECK(fail->check == sph::FailureCheck::density_out_of_band);
    CHECK(fail->particle == 3);
  }
  SUBCASE("the only fluid particle spills: the run stops with a diagnosis") {
    sph::InitialParticles<S2, 2> init;
    init.fluid = {{0.8999, 0.7}};
    init.fluid_velocity = {{1e4, 0}};
    Sol2 s(components<Sol2>(n, artificial(n)), par, init);
    const auto fail = s.step();
    REQUIRE(fail);
    check_reported(s, *fail);
    CHECK(fail->check == sph::FailureCheck::spilled);
    CHECK(fail->quantity == "position along axis 1");
    CHECK(s.fluid_count() == 1);
  }
}

TEST_CASE(
    "monitor: two fluid particles closer than min_distance_fraction dx -> particles_too_close") {
  SingleThread one;
  // The check is off by default; with a threshold of 0.5 dx, half of it apart (more than the
  // construction's min_initial_distance_fraction), at rest, at rho0: p = 0 and v = 0, so
  // nothing moves; the first step's neighbour sums see the pair closer than
  // min_distance_fraction dx.
  CHECK(sph::MonitorSettings{}.min_distance_fraction == 0);
  const double dx = Numbers<S2>().dx, threshold = 0.5;
  const double apart = 0.5 * threshold;
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.5, 0.5}, {0.5 + apart * dx, 0.5}, {0.8, 0.3}};
  auto s = monitor_solver(fluid, {}, 1e-8, threshold);
  const auto fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::particles_too_close);
  CHECK((fail->particle == 1 || fail->particle == 2));
  CHECK(fail->value == doctest::Approx(apart).epsilon(1e-6));
  check_stays_failed(s, *fail);
}

TEST_CASE("monitor: a time step below min_time_step -> time_step_collapse") {
  SingleThread one;
  std::vector<Vec<S2, 2>> fluid{{0.2, 0.2}, {0.5, 0.5}};
  auto s = monitor_solver(fluid, {}, 1.0);  // dt = 0.2 h / c0 = 1.3e-4 s < 1 s
  const auto fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::time_step_collapse);
  CHECK(fail->value == doctest::Approx(0.2 * Numbers<S2>().h / Numbers<S2>().c0).epsilon(1e-12));
  check_stays_failed(s, *fail);
}

TEST_CASE("monitor: a fast particle is kept within the skin by the time step") {
  SingleThread one;
  // A 6 x 6 block at rest and one isolated fluid particle moving at c0: nothing interacts with
  // it, so without the neighbour-search limit dt = C h / c0 and it would move 2 C h = 0.4 h in
  // a step, beyond skin / 2 = 0.06 h. The limit dt <= 0.45 skin / |v|max binds instead.
  const Numbers<S2> n;
  std::vector<Vec<S2, 2>> fluid = sph::fill_box(sph::Box<S2, 2>{{0.1, 0.1}, {0.16, 0.16}}, n.dx);
  std::vector<Vec<S2, 2>> vel(fluid.size(), Vec<S2, 2>::Zero());
  fluid.push_back({0.5, 0.5});
  vel.push_back({n.c0, 0});
  auto s = monitor_solver(fluid, vel);
  for (int k = 0; k < 20; ++k) REQUIRE_FALSE(s.step());
  const double skin = 0.12 * double(n.h);
  CHECK(double(s.last_time_step()) == doctest::Approx(0.45 * skin / double(n.c0)).epsilon(1e-9));
}

TEST_CASE("monitor: a particle displaced beyond skin / 2 within a step has its lists rebuilt") {
  SingleThread one;
  // An isolated particle at rest under a huge gravity g, Courant number 1: dt = sqrt(h / g)
  // (below h / c0), and the symplectic step moves it g dt^2 / 2 = h / 2, beyond skin / 2 =
  // 0.3 h (skin = 0.6 h at C = 1). Its speed at the start of the step is 0, so the time step's
  // neighbour-search limit cannot see it coming. Both of the step's evaluations saw it where
  // the lists put it (the half step moves it by dt/2 times its velocity then, 0), so the step
  // stands, and the lists are built again for what follows it (shifting, the filter, probes).
  const Numbers<S2> n;
  sph::InitialParticles<S2, 2> init;
  init.fluid = {{0.5, 0.9}};
  auto par = parameters<S2, 2>(n, 0.0, 1.0, 1e6);
  par.courant = 1;
  Sol2 s(components<Sol2>(n, artificial(n)), par, init);
  REQUIRE_FALSE(s.step());
  const double dt = double(s.last_time_step());
  CHECK(dt == doctest::Approx(std::sqrt(double(n.h) / 1e6)).epsilon(1e-9));
  const double fell = 0.9 - double(s.position(0)[1]);
  CHECK(fell == doctest::Approx(1e6 * dt * dt / 2).epsilon(1e-5));
  CHECK(fell > double(s.skin()) / 2);
  CHECK(s.counters().skin_sorts == 1);
  CHECK(s.counters().steps == 1);
}

/// An integrator that moves the first moving particle by `jump` between two rate evaluations,
/// as no integrator of the library can (their time step keeps a half step within 0.225 skin).
template <std::floating_point S>
struct JumpingIntegrator {
  static constexpr int evaluations_per_step = 2;
  S jump = 0;
  template <class Sys>
  S step(Sys& sys) {
    sys.evaluate_rates();
    const S dt = sys.time_step();
    sys.x(0)[sys.moving().first] += jump;
    sys.evaluate_rates();
    return dt;
  }
  void reorder(std::span<const std::uint32_t>) {}
  std::size_t storage_bytes() const { return 0; }
};

TEST_CASE("monitor: a rate evaluation beyond skin / 2 of the lists -> moved_beyond_skin") {
  SingleThread one;
  using Jumping =
      SolverOf<S2, 2, sph::ArtificialViscosity<S2>, sph::NoDensityTreatment, JumpingIntegrator<S2>>;
  const Numbers<S2> n;
  sph::InitialParticles<S2, 2> init;
  init.fluid = {{0.2, 0.2}, {0.5, 0.5}};
  const auto par = parameters<S2, 2>(n, 0.0, 1.0);
  for (const double fraction : {0.4, 0.8}) {
    CAPTURE(fraction);
    auto c = components<Jumping>(n, artificial(n));
    Jumping probe(c, par, init);
    c.integrator.jump = S2(fraction * double(probe.skin()));
    Jumping s(c, par, init);
    const auto fail = s.step();
    if (fraction < 0.5) {
      CHECK_FALSE(fail);  // within skin/2: the evaluation's lists were valid
      continue;
    }
    REQUIRE(fail);
    CHECK(fail->check == sph::FailureCheck::moved_beyond_skin);
    CHECK(fail->value == doctest::Approx(2 * fraction).epsilon(1e-5));
    CHECK(fail->time == s.time());
    CHECK(fail->step == 1);
    check_stays_failed(s, *fail);
  }
}

TEST_CASE("monitor: a non-finite value produced in a step -> non_finite") {
  SingleThread one;
  // A density of 1e-300 is finite and positive, so the step takes it (a NaN handed in would be
  // refused before the step: test_handed_state.cpp), but its pressure term p / rho^2 overflows
  // to infinity, and so do the accelerations of the pair: the step ends with a non-finite
  // density, position or velocity.
  const double dx = Numbers<S2>().dx;
  std::vector<Vec<S2, 2>> fluid{{0.5, 0.5}, {0.5 + dx, 0.5}};
  auto s = monitor_solver(fluid);
  s.rho()[s.boundary_count() + 1] = 1e-300;
  const auto fail = s.step();
  REQUIRE(fail);
  CHECK(fail->check == sph::FailureCheck::non_finite);
  CHECK(fail->step == 1);
  CHECK((fail->quantity == "density" || fail->quantity == "position" ||
         fail->quantity == "velocity"));
  CHECK(!std::isfinite(fail->value));
  CHECK(fail->message().find("non-finite value") != std::string::npos);
  // it stays failed (check_stays_failed compares positions, which are NaN here)
  const auto again = s.step();
  REQUIRE(again);
  CHECK(again->check == fail->check);
  CHECK(again->particle == fail->particle);
  CHECK(s.counters().steps == 1);
}

TEST_CASE("monitor: a wall density at or below zero -> density_out_of_band") {
  SingleThread one;
  auto s = leaving_block(false);
  REQUIRE(!s.step());
  s.rho()[0] = -1;  // what a long enough suction does without clamp_suction
  const auto fail = s.step();
  REQUIRE(fail);
  check_reported(s, *fail);
  CHECK(fail->check == sph::FailureCheck::density_out_of_band);
  CHECK(fail->quantity == "boundary density");
  CHECK(fail->value <= 0);
  check_stays_failed(s, *fail);
  // with the clamp the same poke is repaired before the next evaluation
  auto clamped = leaving_block(true);
  REQUIRE(!clamped.step());
  clamped.rho()[0] = -1;
  CHECK(!clamped.step());
  CHECK(clamped.density(0) >= rho0);
}

TEST_CASE("monitor: a quiet scene raises nothing") {
  SingleThread one;
  // the control: the same kind of scene as above with nothing wrong runs without a diagnosis
  const Numbers<S2> n;
  auto s = monitor_solver(sph::fill_box(sph::Box<S2, 2>{{0.1, 0.1}, {0.2, 0.2}}, n.dx));
  for (int k = 0; k < 10; ++k) REQUIRE(!s.step());
  CHECK(!s.failure());
  CHECK(s.counters().steps == 10);
}
