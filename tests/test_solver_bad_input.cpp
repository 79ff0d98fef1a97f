/// Unit tests of sph::Solver's constructor: bad parameters and particles are rejected with a
/// message naming the parameter.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "solver_test_support.hpp"

namespace {

using namespace sph_test;  // the shared solver scenes and helpers

void check_rejected(const sph::SolverParameters<S2, 2>& par,
                    const sph::InitialParticles<S2, 2>& init, const std::string& name,
                    double kernel_h = -1) {
  Numbers<S2> n;
  if (kernel_h > 0) n.h = kernel_h;
  auto comps = components<Sol2>(n, artificial(Numbers<S2>()));
  try {
    Sol2 s(comps, par, init);
    FAIL("accepted bad " << name);
  } catch (const sph::invalid_argument& e) {
    INFO(e.what());
    // "sph: <name> = <value>: ..." or "sph: <name> lies outside ...": the message starts with it
    CHECK(std::string(e.what()).rfind("sph: " + name + " ", 0) == 0);
  }
}

}  // namespace

TEST_CASE("solver: the constructor rejects bad input and names the parameter") {
  SingleThread one;
  const Numbers<S2> n;
  const auto good = parameters<S2, 2>(n, 0.0, 1.0);
  sph::InitialParticles<S2, 2> init;
  init.fluid = sph::fill_box(sph::Box<S2, 2>{{0.1, 0.1}, {0.2, 0.2}}, n.dx);
  // the good configuration is accepted
  CHECK_NOTHROW(Sol2(components<Sol2>(n, artificial(n)), good, init));
  {
    auto p = good;
    p.courant = 1.0;  // the closed end of (0, 1]
    CHECK_NOTHROW(Sol2(components<Sol2>(n, artificial(n)), p, init));
  }
  for (double bad : {0.0, -0.01, std::nan("")}) {
    auto p = good;
    p.dx = bad;
    check_rejected(p, init, "dx");
  }
  for (double bad : {0.0, -0.013}) {
    auto p = good;
    p.h = bad;
    check_rejected(p, init, "h");
  }
  for (double bad : {0.0, -20.0}) {
    auto p = good;
    p.c0 = bad;
    check_rejected(p, init, "c0");
  }
  for (double bad : {0.0, -0.1, 1.0001, 2.0}) {
    auto p = good;
    p.courant = bad;
    check_rejected(p, init, "courant");
  }
  {
    auto bad_init = init;
    bad_init.fluid[3] = {1.5, 0.5};
    check_rejected(good, bad_init, "fluid particle 3");
    bad_init.fluid[3] = {0.5, -0.001};
    check_rejected(good, bad_init, "fluid particle 3");
  }
  {
    // Values a user hands in that are not numbers: each is named, none reaches the loops.
    auto bad_init = init;
    bad_init.fluid[2] = {NAN, 0.15};
    check_rejected(good, bad_init, "fluid particle 2");
    bad_init = init;
    bad_init.fluid_velocity.assign(init.fluid.size(), {0, 0});
    bad_init.fluid_velocity[4] = {0, INFINITY};
    check_rejected(good, bad_init, "fluid_velocity[4]");
    bad_init = init;
    bad_init.fluid_density.assign(init.fluid.size(), 1000);
    bad_init.fluid_density[1] = NAN;
    check_rejected(good, bad_init, "fluid_density[1]");
  }
  check_rejected(good, init, "kernel h", 1.5 * n.h);
}
