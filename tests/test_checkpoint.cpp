/// Checkpoints: a run stopped, written to a checkpoint file, read back into a fresh solver and
/// continued is bitwise identical to the run that went straight through, for every integrator
/// (Verlet keeps history between steps), with the MLS filter's period crossing the restart;
/// truncated, corrupted, foreign and wrong-version files and mismatched solvers are refused.
#include <doctest/doctest.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sph/sph.hpp>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace {

using S = float;
constexpr int D = 2;
using V = sph::Vec<S, D>;

/// A 2D water column (0.2 m x 0.3 m, dx = 1 cm) collapsing in a 0.6 m tank with two wall
/// layers; the filter and the integrator are the template parameters.
template <class Filter, class Integ, class Visc = sph::ArtificialViscosity<S>>
struct Column {
  using Solver = sph::Solver<S, D, sph::WendlandC2<S, D>, sph::Tait<S>, Visc, Filter, Integ,
                             sph::DynamicBoundary<S>, sph::Xsph<S>>;
  sph::SolverParameters<S, D> par;
  sph::InitialParticles<S, D> init;
  typename Solver::ComponentsType components;

  Column(Filter filter, Integ integ, Visc visc)
      : components{
            sph::WendlandC2<S, D>(S(0.013)),  sph::Tait<S>(S(1000), S(20)), visc, filter, integ,
            sph::DynamicBoundary<S>(S(1000)), sph::Xsph<S>(S(0.5))} {
    par.dx = S(0.01);
    par.h = S(0.013);
    par.rho0 = S(1000);
    par.c0 = S(20);
    par.gravity = V(0, S(-9.81));
    par.domain.lo = V(S(-0.1), S(-0.1));
    par.domain.hi = V(S(0.7), S(0.8));
    init.fluid = sph::fill_box(sph::Box<S, D>{V(0, 0), V(S(0.2), S(0.3))}, par.dx);
    init.boundary = sph::tank_walls(sph::Box<S, D>{V(0, 0), V(S(0.6), S(0.6))}, par.dx, 2, true);
  }

  Solver make() const { return Solver(components, par, init); }
};

template <class Sol>
void steps(Sol& s, int n) {
  for (int k = 0; k < n; ++k) REQUIRE(!s.step());
}

/// Every particle (by id) has bitwise the same position, velocity and density.
template <class Sol>
void require_identical(const Sol& a, const Sol& b) {
  REQUIRE(a.size() == b.size());
  CHECK(a.time() == b.time());
  CHECK(a.counters().steps == b.counters().steps);
  CHECK(a.counters().filter_applications == b.counters().filter_applications);
  CHECK(a.counters().interactions == b.counters().interactions);
  // ids run up to the count at construction, removed particles included
  std::vector<std::size_t> where(a.size() + a.exclusions().size(), b.size());
  for (std::size_t i = 0; i < b.size(); ++i) where[b.id(i)] = i;
  std::size_t differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const std::size_t j = where[a.id(i)];
    if (j == b.size()) {
      ++differ;
      continue;
    }
    if (a.position(i) != b.position(j) || a.velocity(i) != b.velocity(j) ||
        a.density(i) != b.density(j)) {
      ++differ;
    }
  }
  CHECK(differ == 0);
}

/// A file in the temporary folder, named with this process's id: two test runs at once (CI
/// beside a developer's run) must not write each other's checkpoints.
std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("sph_test_" + std::to_string(::getpid()) + "_" + name);
}

template <class Scene>
void continues_bit_for_bit(const Scene& scene) {
  sph_test::SingleThread one;
  auto straight = scene.make();
  steps(straight, 40);

  auto first = scene.make();
  steps(first, 17);
  sph::StateWriter w;
  first.save_state(w);
  const auto path = temp_file("continue.sphc");
  sph::write_checkpoint_file(path, w.bytes());
  CHECK(!std::filesystem::exists(path.string() + ".tmp"));

  auto resumed = scene.make();
  const std::string payload = sph::read_checkpoint_file(path);
  sph::StateReader r(payload);
  resumed.load_state(r);
  CHECK(resumed.time() == first.time());
  steps(resumed, 23);
  require_identical(straight, resumed);
  std::filesystem::remove(path);
}

}  // namespace

TEST_CASE("checkpoint: a resumed run continues bit for bit") {
  const sph::ArtificialViscosity<S> art({.alpha = S(0.1), .h = S(0.013), .c0 = S(20)});
  SUBCASE("symplectic, no filter") {
    continues_bit_for_bit(Column(sph::NoDensityTreatment{}, sph::Symplectic<S, D>(), art));
  }
  SUBCASE("predictor-corrector, MLS every 5 steps across the restart") {
    continues_bit_for_bit(Column(sph::MlsFilter(5), sph::PredictorCorrector<S, D>(), art));
  }
  SUBCASE("Verlet (history between steps), first-order step every 7") {
    continues_bit_for_bit(Column(sph::NoDensityTreatment{}, sph::Verlet<S, D>(7), art));
  }
  SUBCASE("Verlet with laminar + SPS and MLS") {
    const sph::LaminarSpsViscosity<S> sps({.nu0 = S(1e-6), .h = S(0.013), .dl = S(0.01)});
    continues_bit_for_bit(Column(sph::MlsFilter(5), sph::Verlet<S, D>(7), sps));
  }
}

TEST_CASE("checkpoint: a run that removed fluid particles resumes bit for bit") {
  // Verlet keeps v^{n-1} and rho^{n-1} per particle: removing a particle must remove its history.
  sph_test::SingleThread one;
  const sph::ArtificialViscosity<S> art({.alpha = S(0.1), .h = S(0.013), .c0 = S(20)});
  Column scene(sph::NoDensityTreatment{}, sph::Verlet<S, D>(7), art);
  scene.par.monitor.max_excluded = 2;
  // The same poke in both runs: after 5 steps one fluid particle gets a density far outside the
  // band, so the monitor removes it at the end of the next step.
  auto poked = [&] {
    auto s = scene.make();
    steps(s, 5);
    s.rho()[s.boundary_count() + 3] = S(5000);
    return s;
  };
  auto straight = poked();
  steps(straight, 35);
  REQUIRE(straight.exclusions().size() == 1);
  CHECK(straight.fluid_count() + 1 == scene.init.fluid.size());

  auto first = poked();
  steps(first, 12);
  REQUIRE(first.exclusions().size() == 1);
  sph::StateWriter w;
  first.save_state(w);
  auto resumed = scene.make();
  sph::StateReader r(w.bytes());
  resumed.load_state(r);
  CHECK(resumed.fluid_count() == first.fluid_count());
  REQUIRE(resumed.exclusions().size() == 1);
  CHECK(resumed.exclusions()[0].particle == first.exclusions()[0].particle);
  CHECK(resumed.exclusions()[0].time == first.exclusions()[0].time);
  steps(resumed, 23);
  require_identical(straight, resumed);

  // A checkpoint with more fluid particles than this run has is refused.
  sph::StateWriter full;
  scene.make().save_state(full);
  sph::StateReader rf(full.bytes());
  auto smaller_scene = scene;
  smaller_scene.init.fluid.pop_back();
  auto smaller = smaller_scene.make();
  CHECK_THROWS_WITH_AS(smaller.load_state(rf), doctest::Contains("fluid particles, this run"),
                       sph::checkpoint_error);
}

TEST_CASE("checkpoint: damaged or foreign files are refused before anything is read") {
  const sph::ArtificialViscosity<S> art({.alpha = S(0.1), .h = S(0.013), .c0 = S(20)});
  const Column scene(sph::NoDensityTreatment{}, sph::Verlet<S, D>(7), art);
  auto s = scene.make();
  steps(s, 3);
  sph::StateWriter w;
  s.save_state(w);
  const auto path = temp_file("damaged.sphc");
  sph::write_checkpoint_file(path, w.bytes());
  std::string good;
  {
    std::ifstream in(path, std::ios::binary);
    good.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  auto write = [&](const std::string& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
  };
  auto refused_with = [&](const std::string& needle) {
    std::string message;
    try {
      sph::read_checkpoint_file(path);
    } catch (const sph::checkpoint_error& e) {
      message = e.what();
    }
    INFO("message: " << message);
    CHECK(message.find(needle) != std::string::npos);
  };
  SUBCASE("truncated") {
    write(good.substr(0, good.size() - 100));
    refused_with("truncated");
  }
  SUBCASE("one payload byte flipped") {
    std::string bad = good;
    bad[bad.size() / 2] = char(bad[bad.size() / 2] ^ 0x10);
    write(bad);
    refused_with("corrupted (checksum mismatch)");
  }
  SUBCASE("another format version") {
    std::string bad = good;
    bad[8] = char(bad[8] + 1);
    write(bad);
    refused_with("format version " + std::to_string(sph::checkpoint_format_version + 1) +
                 "; this build reads version " + std::to_string(sph::checkpoint_format_version));
  }
  SUBCASE("not a checkpoint") {
    write("t,H1,H2,H3,H4\n0,0,0,0,0.55\n");
    refused_with("is not an sph checkpoint");
  }
  SUBCASE("missing") {
    std::filesystem::remove(path);
    refused_with("cannot open checkpoint");
  }
  SUBCASE("a solver of another composition") {
    const Column other(sph::NoDensityTreatment{}, sph::Symplectic<S, D>(), art);
    auto t = other.make();
    sph::StateReader r(w.bytes());
    CHECK_THROWS_WITH_AS(t.load_state(r), doctest::Contains("composition and parameters"),
                         sph::checkpoint_error);
    CHECK(t.time() == 0);
    // both compositions named as C++ types, not as typeid's mangled names
    for (const char* written_and_this : {"sph::Verlet<", "sph::Symplectic<"}) {
      sph::StateReader again(w.bytes());
      CHECK_THROWS_WITH_AS(t.load_state(again), doctest::Contains(written_and_this),
                           sph::checkpoint_error);
    }
  }
  SUBCASE("a solver with other parameters") {
    Column other = scene;
    other.par.courant = S(0.3);
    auto t = other.make();
    sph::StateReader r(w.bytes());
    CHECK_THROWS_AS(t.load_state(r), sph::checkpoint_error);
  }
  SUBCASE("a payload cut short inside the solver state") {
    auto t = scene.make();
    sph::StateReader r(std::string_view(w.bytes()).substr(0, w.bytes().size() / 2));
    CHECK_THROWS_WITH_AS(t.load_state(r), doctest::Contains("payload ends inside"),
                         sph::checkpoint_error);
    CHECK(t.time() == 0);
  }
  std::filesystem::remove(path);
}

TEST_CASE("checkpoint: an unstable run is not checkpointed") {
  const sph::ArtificialViscosity<S> art({.alpha = S(0.1), .h = S(0.013), .c0 = S(20)});
  Column scene(sph::NoDensityTreatment{}, sph::Symplectic<S, D>(), art);
  scene.par.monitor.density_band = 1e-6;  // the first step leaves this band
  auto s = scene.make();
  REQUIRE(s.step());
  sph::StateWriter w;
  CHECK_THROWS_WITH_AS(s.save_state(w), doctest::Contains("unstable run cannot be checkpointed"),
                       sph::checkpoint_error);
}
