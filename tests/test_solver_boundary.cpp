/// Unit tests of sph::Solver with the dynamic boundary: clamp_suction keeps a wall that fluid
/// leaves at rho0.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstddef>
#include <limits>

#include "solver_test_support.hpp"

namespace {

using namespace sph_test;  // the shared solver scenes and helpers

double lowest_wall_density(const Sol2& s) {
  double lowest = std::numeric_limits<double>::max();
  for (std::size_t i = 0; i < s.boundary_count(); ++i) lowest = std::min(lowest, s.density(i));
  return lowest;
}

}  // namespace

TEST_CASE("dynamic boundary: clamp_suction keeps a wall that fluid leaves at rho0") {
  SingleThread one;
  // 30 steps of about 2.6e-3 s: the block rises more than 2h = 2.6 cm, out of the walls' reach.
  auto clamped = leaving_block(true);
  auto free = leaving_block(false);
  double lowest_clamped = rho0;
  for (int k = 0; k < 30; ++k) {
    REQUIRE(!clamped.step());
    REQUIRE(!free.step());
    lowest_clamped = std::min(lowest_clamped, lowest_wall_density(clamped));
  }
  CHECK(lowest_clamped == rho0);  // kept at max(rho, rho0) after every step
  // Without the clamp the walls keep the deficit the block left: well below rho0, and no
  // pressure until an impact has made it up.
  const double lowest_free = lowest_wall_density(free);
  MESSAGE("lowest wall density without clamp_suction: " << lowest_free << " kg/m^3");
  CHECK(lowest_free < 0.9 * rho0);
  CHECK(free.pressure(0) ==
        doctest::Approx(sph::Tait<S2>(rho0, leaving_numbers().c0).pressure(free.density(0))));
}
