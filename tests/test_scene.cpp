/// Scene building (include/sph/scene/): lattice counts and placement, tank walls and obstacles,
/// and water at rest at its hydrostatic density.
#include <doctest/doctest.h>

#include <cmath>
#include <sph/sph.hpp>
#include <string>
#include <vector>

namespace {

using V2 = sph::Vec<double, 2>;

/// The message of the sph::invalid_argument f throws ("" if none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const sph::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("scene: fill_box puts round(extent / dx) points per axis, centred in the box") {
  const auto block = sph::fill_box(sph::Box<double, 2>{{0, 0}, {1.0, 0.5}}, 0.1);
  CHECK(block.size() == 50);
  V2 mean = V2::Zero();
  for (const V2& p : block) {
    CHECK((p.array() > 0).all());
    CHECK(p[0] < 1.0);
    CHECK(p[1] < 0.5);
    mean += p / double(block.size());
  }
  CHECK(mean[0] == doctest::Approx(0.5).epsilon(1e-12));
  CHECK(mean[1] == doctest::Approx(0.25).epsilon(1e-12));
  // The nearest whole number of points: 1.04 / 0.1 rounds to 10, 1.06 / 0.1 to 11.
  CHECK(sph::fill_box(sph::Box<double, 2>{{0, 0}, {1.04, 0.1}}, 0.1).size() == 10);
  CHECK(sph::fill_box(sph::Box<double, 2>{{0, 0}, {1.06, 0.1}}, 0.1).size() == 11);
  // First and last points half a spacing inside the faces.
  const auto row = sph::fill_box(sph::Box<double, 3>{{0, 0, 0}, {0.4, 0.1, 0.1}}, 0.1);
  REQUIRE(row.size() == 4);
  CHECK(row.front()[0] == doctest::Approx(0.05));
  CHECK(row.back()[0] == doctest::Approx(0.35));
  CHECK(sph::fill_box(sph::Box<double, 3>{{0, 0, 0}, {0.5, 0.3, 0.2}}, 0.1).size() == 30);
}

TEST_CASE("scene: tank walls and box obstacles have the expected layers") {
  const sph::Box<double, 2> tank{{0, 0}, {1, 1}};
  // Closed: a (10 + 2 * 2)^2 lattice without the 10^2 inside; open top: 14 x 12 without them.
  CHECK(sph::tank_walls(tank, 0.1, 2, false).size() == 14 * 14 - 100);
  const auto open = sph::tank_walls(tank, 0.1, 2, true);
  CHECK(open.size() == 14 * 12 - 100);
  for (const V2& p : open) {
    CHECK(p[1] < 1.0);
    CHECK(!((p.array() > 0).all() && (p.array() < 1).all()));
  }
  // The layers at -(l + 1/2) dx: the wall surface half way between fluid and boundary.
  double lowest = 1;
  for (const V2& p : open) lowest = std::min(lowest, p[1]);
  CHECK(lowest == doctest::Approx(-0.15));
  // A 4 x 4 block: its shell of one layer is 12 points, 10 standing on the floor.
  const sph::Box<double, 2> box{{0, 0}, {0.4, 0.4}};
  CHECK(sph::box_obstacle(box, 0.1, 1, false).size() == 12);
  CHECK(sph::box_obstacle(box, 0.1, 1, true).size() == 10);
  CHECK(sph::box_obstacle(box, 0.1, 2, false).size() == 16);
  auto block = sph::fill_box(sph::Box<double, 2>{{0, 0}, {1, 1}}, 0.1);
  sph::remove_inside(block, box);
  CHECK(block.size() == 100 - 16);
}

TEST_CASE("scene: wall_layers_for covers the kernel support of a particle at the wall surface") {
  // Brute force: a particle at the middle of the floor's surface (y = 0) of a tank whose walls
  // have `layers` layers, and every point of the tank's lattice below the surface within the
  // support; the walls cover the support when every one of those points is a wall particle.
  const double dx = 0.1;
  const sph::Box<double, 2> tank{{0, 0}, {1, 1}};
  auto covered = [&](double support, int layers) {
    const auto walls = sph::tank_walls(tank, dx, layers, true);
    const V2 surface(0.5, 0);
    for (int i = -15; i < 25; ++i) {
      for (int j = -15; j < 0; ++j) {
        const V2 p((i + 0.5) * dx, (j + 0.5) * dx);
        if ((p - surface).norm() >= support) continue;
        bool present = false;
        for (const V2& w : walls) present = present || (w - p).norm() < 1e-9;
        if (!present) return false;
      }
    }
    return true;
  };
  for (const double ratio : {0.4, 1.0, 1.7, 2.0, 2.6, 3.0, 3.2, 4.4}) {
    CAPTURE(ratio);
    const int layers = sph::wall_layers_for(ratio * dx, dx);
    CHECK(covered(ratio * dx, layers));
    // and no fewer do
    if (layers > 1) CHECK_FALSE(covered(ratio * dx, layers - 1));
  }
  // Wendland C2 and the cubic spline at h = 1.3 dx: 3 layers, one more than the paper's 2.
  CHECK(sph::wall_layers_for(2.6f * 0.04f, 0.04f) == 3);
  CHECK(error_of([] { sph::wall_layers_for(0.0, 0.1); }).find("support = 0") != std::string::npos);
  CHECK(error_of([] { sph::wall_layers_for(0.1, -1.0); }).find("dx = -1") != std::string::npos);
  CHECK(error_of([] { sph::wall_layers_for(1.2, 0.1); }).find("support / dx = 12") !=
        std::string::npos);
}

TEST_CASE("scene: bad lattice and wall input names the parameter") {
  const sph::Box<double, 2> box{{0, 0}, {1, 1}};
  CHECK(error_of([&] { sph::fill_box(box, 0.0); }).find("dx = 0") != std::string::npos);
  CHECK(error_of([&] {
          sph::fill_box(sph::Box<double, 2>{{0, 0}, {-1, 1}}, 0.1);
        }).find("box extent along axis 0 = -1: must be >= 0") != std::string::npos);
  CHECK(error_of([&] {
          sph::tank_walls(box, 0.1, 0, true);
        }).find("layers = 0: must be in [1, 10]") != std::string::npos);
  CHECK(error_of([&] { sph::box_obstacle(box, 0.1, 11, true); }).find("layers = 11") !=
        std::string::npos);
}

TEST_CASE("scene: hydrostatic_density is the inverse of the equation of state at rho0 g d") {
  const double rho0 = 1000, g = 9.81, surface = 0.55;
  const sph::Tait<double> tait(rho0, 10 * std::sqrt(g * surface));
  const sph::Linear<double> linear(rho0, 10 * std::sqrt(g * surface));
  for (double z : {0.0, 0.1, 0.3, 0.5}) {
    const double p = rho0 * g * (surface - z);
    CHECK(tait.pressure(sph::hydrostatic_density(tait, g, surface, z)) ==
          doctest::Approx(p).epsilon(1e-10));
    CHECK(linear.pressure(sph::hydrostatic_density(linear, g, surface, z)) ==
          doctest::Approx(p).epsilon(1e-10));
  }
  CHECK(sph::hydrostatic_density(tait, g, surface, surface) == rho0);  // p = 0 at the surface
  CHECK(sph::hydrostatic_density(tait, g, surface, 0.0) > rho0);
  CHECK(error_of([&] {
          sph::hydrostatic_density(tait, -g, surface, 0.0);
        }).find("g = -9.81: must be finite and > 0") != std::string::npos);
}

TEST_CASE(
    "scene: set_hydrostatic_densities starts water and wet walls at rest, dry walls at rho0") {
  const double rho0 = 1000, g = 9.81, H = 0.3, dx = 0.02;
  const sph::Tait<double> eos(rho0, 10 * std::sqrt(g * H));
  sph::InitialParticles<double, 2> init;
  init.fluid = sph::fill_box(sph::Box<double, 2>{{0, 0}, {0.2, H}}, dx);
  init.boundary = sph::tank_walls(sph::Box<double, 2>{{0, 0}, {0.6, 0.5}}, dx, 2, true);
  // Wet: the walls under and behind the column (x < 0.2).
  sph::set_hydrostatic_densities(init, eos, g, H, [](const V2& p) { return p[0] < 0.2; });
  REQUIRE(init.fluid_density.size() == init.fluid.size());
  REQUIRE(init.boundary_density.size() == init.boundary.size());
  for (std::size_t k = 0; k < init.fluid.size(); ++k) {
    CHECK(eos.pressure(init.fluid_density[k]) ==
          doctest::Approx(rho0 * g * (H - init.fluid[k][1])).epsilon(1e-10));
  }
  int wet = 0, dry = 0, above = 0;
  for (std::size_t k = 0; k < init.boundary.size(); ++k) {
    const V2& p = init.boundary[k];
    const double rho = init.boundary_density[k];
    if (p[0] >= 0.2) {
      CHECK(rho == rho0);
      ++dry;
    } else if (p[1] >= H) {
      CHECK(rho == rho0);  // the wall above the surface: p = 0
      ++above;
    } else {
      CHECK(eos.pressure(rho) == doctest::Approx(rho0 * g * (H - p[1])).epsilon(1e-10));
      ++wet;
    }
  }
  CHECK(wet > 0);
  CHECK(dry > 0);
  CHECK(above > 0);
  // Every wall wet: a tank filled wall to wall.
  sph::set_hydrostatic_densities(init, eos, g, H);
  for (std::size_t k = 0; k < init.boundary.size(); ++k) {
    CHECK(init.boundary_density[k] ==
          sph::hydrostatic_density(eos, g, H, std::min(init.boundary[k][1], H)));
  }
  CHECK(error_of([&] {
          sph::set_hydrostatic_densities(init, eos, 0.0, H);
        }).find("g = 0: must be finite and > 0") != std::string::npos);
  CHECK(error_of([&] {
          sph::set_hydrostatic_densities(init, eos, g, 0.1);
        }).find("fluid[50] height = 0.11: must be <= surface = 0.1") != std::string::npos);
  CHECK(error_of([&] {
          sph::set_hydrostatic_densities(init, eos, g, double(NAN));
        }).find("surface = nan: must be finite") != std::string::npos);
}
