/// What a solver reports about its particles and its neighbour search: which indices are
/// boundary, fluid and mirror ghosts (for_each_near visits all three), and the skin and reach
/// it uses, which examples need before a solver exists.
#include <doctest/doctest.h>

#include <cstddef>
#include <sph/sph.hpp>
#include <vector>

#include "solver_test_support.hpp"

namespace {
using namespace sph_test;

TEST_CASE("accessors: boundary, fluid and mirror ghost indices are told apart") {
  using S = double;
  using Sol = SolverOf<S, 2, sph::ArtificialViscosity<S>>;
  const Numbers<S> n;
  sph::InitialParticles<S, 2> init;
  init.fluid = sph::fill_box(sph::Box<S, 2>{{0.1, 0.1}, {0.3, 0.5}}, n.dx);
  init.boundary = sph::fill_box(sph::Box<S, 2>{{0.1, 0.05}, {0.3, 0.08}}, n.dx);
  auto par = parameters<S, 2>(n, 0.0, 1.0);
  par.symmetry_axis = 1;
  par.symmetry_position = 0.5;
  const Sol s(components<Sol>(n, artificial(n)), par, init);
  REQUIRE(s.boundary_count() == init.boundary.size());
  REQUIRE(s.fluid_count() == init.fluid.size());
  std::size_t boundary = 0, fluid = 0, ghosts = 0;
  for (const double y : {0.07, 0.3, 0.495}) {
    s.for_each_near(Vec<S, 2>(0.2, y), [&](std::size_t j, const auto&, S) {
      const int kinds = int(s.is_boundary(j)) + int(s.is_fluid(j)) + int(s.is_ghost(j));
      CHECK(kinds == 1);  // every index is exactly one of the three
      boundary += s.is_boundary(j) ? 1 : 0;
      fluid += s.is_fluid(j) ? 1 : 0;
      ghosts += s.is_ghost(j) ? 1 : 0;
      CHECK(s.is_ghost(j) == (j >= s.size()));
    });
  }
  CHECK(boundary > 0);
  CHECK(fluid > 0);
  CHECK(ghosts > 0);  // the point 5 mm below the plane sees the mirrored water above it
}

TEST_CASE("accessors: skin and reach are the documented defaults, or the skin given") {
  using S = float;
  using Sol = SolverOf<S, 3, sph::ArtificialViscosity<S>>;
  const Numbers<S> n;
  sph::InitialParticles<S, 3> init;
  init.fluid = sph::fill_box(sph::Box<S, 3>{{0.1f, 0.1f, 0.1f}, {0.2f, 0.2f, 0.2f}}, n.dx);
  auto par = parameters<S, 3>(n, 0.0f, 0.5f);
  for (const S courant : {0.1f, 0.2f, 0.5f}) {
    par.courant = courant;
    par.skin = -1;
    const Sol s(components<Sol>(n, artificial(n)), par, init);
    CHECK(s.skin() == sph::default_skin(n.h, courant));
    CHECK(s.skin() == doctest::Approx(n.h * std::max(0.1f, 0.6f * courant)));
    CHECK(s.reach() == s.radius() + s.skin());
  }
  par.skin = 0.5f * n.h;
  const Sol given(components<Sol>(n, artificial(n)), par, init);
  CHECK(given.skin() == 0.5f * n.h);
}

}  // namespace
