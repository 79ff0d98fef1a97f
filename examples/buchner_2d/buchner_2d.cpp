// buchner_2d: the 2D dam break of Buchner (2002, PhD thesis, TU Delft; the MARIN experiment):
// a water column 2H long and H = 0.6 m high against the left wall of a 3.22 m tank, dry bed,
// pressure measured on the far wall. Writes the wall pressure p/(rho g H) at the sensors P1
// (z = 0.16 m) and P2 (z = 0.584 m) against T = t sqrt(g/H) to OUT/pressure.csv, compares P1
// and P2 with the measured series, writes the comparison to OUT/targets.csv and, when gnuplot is
// on the PATH, plots both to OUT/pressure.png with buchner_2d.gp. See docs/examples.md.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <sph/sph.hpp>
#include <string>
#include <vector>

#include "buchner_metrics.hpp"
#include "common/cli.hpp"
#include "common/csv.hpp"
#include "common/gnuplot.hpp"
#include "common/output_folder.hpp"

#ifndef SPH_BUCHNER_DATA_DIR
#error "SPH_BUCHNER_DATA_DIR must name examples/data (buchner2002_P1.csv, buchner2002_P2.csv)"
#endif
#ifndef SPH_BUCHNER_PLOT_SCRIPT
#error "SPH_BUCHNER_PLOT_SCRIPT must name examples/buchner_2d/buchner_2d.gp"
#endif

namespace {

using S = double;
constexpr int D = 2;
using V = sph::Vec<S, D>;
using Kernel = sph::WendlandC2<S, D>;
/// Symplectic + delta-SPH + artificial viscosity + Fickian shifting, the components of the
/// MARIN scene's case 13 (docs/dambreak.md, there with alpha 0) with alpha 0.02, no XSPH, dynamic
/// (dbc) or modified dynamic (mdbc) boundary particles.
template <class Boundary>
using BuchnerSolver =
    sph::Solver<S, D, Kernel, sph::Tait<S>, sph::ArtificialViscosity<S>, sph::DeltaSph<S>,
                sph::Symplectic<S, D>, Boundary, sph::Xsph<S>, sph::FickianShifting<S, D>>;

constexpr S gravity = 9.81;       // [m/s^2]
constexpr S rest_density = 1000;  // [kg/m^3]
constexpr S depth = 0.6;          // H [m]: the column is 2H long and H high
constexpr S tank_length = 3.22;   // [m], 5.366 H (the run's is a whole number of dx near it)
// Open-top walls 4H high, as TrixiParticles' tank (validation/dam_break_2d); the domain reaches
// 8H, so that the jet up the far wall may rise above them and fall back.
constexpr S wall_height = 4 * depth;

constexpr const char* usage =
    R"(usage: sph-buchner-2d [--per-h N] [--boundary dbc|mdbc] [--alpha A] [--wall-factor F]
                      [--c0-factor F] [--t-end T] [--sensor-offset-h X]
                      [--sensor-min-sum K] [--out DIR]

2D dam break of Buchner (2002): a column 2H long, H = 0.6 m high, against the left wall of a
tank 3.22 m long (rounded to a whole number of dx); wall pressure at P1 (z = 0.16 m) and P2
(z = 0.584 m) on the far wall.
  --per-h N        particle spacing dx = H / N, N an integer in [10, 200]           [40]
  --boundary NAME  dbc (dynamic boundary particles) | mdbc (modified, English et al.
                   2022)                                                           [mdbc]
  --alpha A        artificial viscosity alpha, in [0, 1]                           [0.02]
  --wall-factor F  the walls' share of it: alpha F between fluid and wall particles,
                   F in [0, 10] (DualSPHysics' ViscoBoundFactor)                   [1]
  --c0-factor F    sound speed c0 = F sqrt(g H), F in [5, 80]                      [10]
  --t-end T        dimensionless end time T = t sqrt(g/H), in (0, 8]              [7]
  --sensor-offset-h X  the sensors read the fluid X h from the wall, X in [0, 3]     [1.5]
  --sensor-min-sum K   a sensor is dry where the kernel sum is below K, in [0, 1]    [0.5]
  --out DIR        output folder: pressure.csv, targets.csv (and pressure.png)    [out/buchner_2d]
Exit status: 0 completed, 1 unstable or an output could not be written, 2 bad option.
)";

struct Options {
  int per_h = 40;
  std::string boundary = "mdbc";
  double alpha = 0.02;
  double wall_factor = 1;
  double c0_factor = 10;
  double t_end = 7.0;
  double sensor_offset_h = 1.5;
  double sensor_min_sum = 0.5;
  std::string out = "out/buchner_2d";
  bool help = false;
};

/// A numeric option: its name, its range and where the value goes.
struct NumericOption {
  const char* name;
  double lo, hi;
  bool integer;
  double Options::*value;
};

/// Parses the command line; an empty result means: exit with status 2 (the reason is printed).
std::optional<Options> parse_options(int argc, char** argv) {
  Options options;
  double per_h = options.per_h;
  const NumericOption numeric[] = {{"--alpha", 0, 1, false, &Options::alpha},
                                   {"--wall-factor", 0, 10, false, &Options::wall_factor},
                                   {"--c0-factor", 5, 80, false, &Options::c0_factor},
                                   {"--t-end", 0, 8, false, &Options::t_end},
                                   {"--sensor-offset-h", 0, 3, false, &Options::sensor_offset_h},
                                   {"--sensor-min-sum", 0, 1, false, &Options::sensor_min_sum}};
  for (int k = 1; k < argc; ++k) {
    const std::string name = argv[k];
    if (name == "--help") {
      options.help = true;
      return options;
    }
    const auto option = std::find_if(std::begin(numeric), std::end(numeric),
                                     [&](const NumericOption& n) { return name == n.name; });
    const bool known =
        name == "--per-h" || name == "--boundary" || name == "--out" || option != std::end(numeric);
    if (!known) {
      std::fprintf(stderr, "unknown option: %s\n%s", name.c_str(), usage);
      return std::nullopt;
    }
    if (k + 1 >= argc) {
      std::fprintf(stderr, "missing value for %s\n%s", name.c_str(), usage);
      return std::nullopt;
    }
    const std::string text = argv[++k];
    if (name == "--out") {
      options.out = text;
      continue;
    }
    if (name == "--boundary") {
      if (text != "dbc" && text != "mdbc") {
        std::fprintf(stderr, "bad value for --boundary: %s (must be dbc or mdbc)\n", text.c_str());
        return std::nullopt;
      }
      options.boundary = text;
      continue;
    }
    const double value = examples::parse_number(text).value_or(NAN);  // NaN fails every range
    if (name == "--per-h") {
      if (!(value >= 10 && value <= 200 && value == std::floor(value))) {
        std::fprintf(stderr, "bad value for --per-h: %s (must be an integer in [10, 200])\n",
                     text.c_str());
        return std::nullopt;
      }
      per_h = value;
      continue;
    }
    // --t-end's range is open at 0: a run of no time is refused
    const bool open_lo = std::string(option->name) == "--t-end";
    if (!(value >= option->lo && value <= option->hi) || (open_lo && value == option->lo)) {
      std::fprintf(stderr, "bad value for %s: %s (must be in %c%g, %g])\n", option->name,
                   text.c_str(), open_lo ? '(' : '[', option->lo, option->hi);
      return std::nullopt;
    }
    options.*(option->value) = value;
  }
  options.per_h = int(per_h);
  return options;
}

/// The measured series of one sensor (lines "T,p" after '#' comments and a header line);
/// empty if unreadable.
buchner::Series read_measured(const std::string& path) {
  buchner::Series series;
  try {
    for (const auto& row : examples::read_csv_rows(path, 2)) {
      series.T.push_back(row[0]);
      series.p.push_back(row[1]);
    }
  } catch (const std::runtime_error&) {
    series = {};
  }
  return series;
}

/// Runs the scene with boundary B; returns the exit status.
template <class Boundary>
int run(const Options& o) {
  using Solver = BuchnerSolver<Boundary>;
  constexpr bool ghost_nodes = sph::detail::interpolates_density<Boundary>;
  const auto started = std::chrono::steady_clock::now();
  const S H = depth, dx = H / o.per_h, h = 1.3 * dx;
  const S c0 = S(o.c0_factor) * std::sqrt(gravity * H);
  const S time_unit = std::sqrt(H / gravity);  // t = T time_unit
  const sph::Tait<S> eos(rest_density, c0);

  // The column stands at rest before the release: the fluid and the walls under and behind it
  // start at the hydrostatic density of their depth; the rest of the floor is dry, at rho0.
  // Three wall layers cover the kernel support 2h = 2.6 dx. The tank is a whole number of
  // spacings long (3.225 m at H/40, 3.22 at H/60, 3.2175 at H/80), so that the wall lattice, which
  // tank_walls centres on the box, stands dx/2 from the fluid lattice at both ends.
  const S length = std::round(tank_length / dx) * dx;
  const sph::Box<S, D> tank{V(0, 0), V(length, wall_height)};
  sph::InitialParticles<S, D> init;
  init.fluid = sph::fill_box(sph::Box<S, D>{V(0, 0), V(2 * H, H)}, dx);
  init.boundary = sph::tank_walls(tank, dx, 3, true);
  if constexpr (ghost_nodes)
    init.boundary_ghost_offset = sph::ghost_offsets_inside(tank, init.boundary);
  sph::set_hydrostatic_densities(init, eos, gravity, H, [&](const V& p) { return p[0] < 2 * H; });

  sph::SolverParameters<S, D> par;
  par.dx = dx;
  par.h = h;
  par.rho0 = rest_density;
  par.c0 = c0;
  par.gravity = V(0, -gravity);
  const S margin = 6 * dx;  // beyond the 3 wall layers
  par.domain.lo = V(-margin, -margin);
  par.domain.hi = V(length + margin, 2 * wall_height);

  const Boundary boundary = [] {
    if constexpr (ghost_nodes) {
      return Boundary({.rho0 = rest_density});
    } else {
      return Boundary(rest_density);
    }
  }();
  Solver solver(
      {Kernel(h), eos,
       sph::ArtificialViscosity<S>(
           {.alpha = S(o.alpha), .h = h, .c0 = c0, .wall_factor = S(o.wall_factor)}),
       sph::DeltaSph<S>({.delta = 0.1, .h = h, .c0 = c0, .rho0 = rest_density, .g = gravity}),
       sph::Symplectic<S, D>{}, boundary, sph::Xsph<S>(0), sph::FickianShifting<S, D>({.h = h})},
      par, init);

  // The sensors on the far wall, read as sph::wall_pressure reads them (Shepard interpolation
  // of the fluid sensor_offset_h h from the face, dry below a kernel sum of 0.5), every step.
  const double sensor_z[2] = {0.16, 0.584};
  const sph::Vec<double, D> into_fluid(-1, 0);
  const sph::WallPressureSettings reading{.offset_h = o.sensor_offset_h,
                                          .min_kernel_sum = o.sensor_min_sum};
  buchner::Series p1, p2;
  const double pressure_unit = rest_density * gravity * H;
  // The surge front reaches the far wall when a fluid particle stands where the last column of
  // a full tank would, dx/2 from the face.
  std::optional<double> front_arrival;
  S highest = 0;  // the highest fluid particle so far [m]
  auto sample = [&](const Solver& s) {
    const double T = double(s.time() / time_unit);
    {
      const auto [first, last] = s.fluid_range();
      for (std::size_t i = first; i < last; ++i) highest = std::max(highest, s.position(i)[1]);
    }
    if (!front_arrival) {
      const auto [first, last] = s.fluid_range();
      for (std::size_t i = first; i < last && !front_arrival; ++i) {
        if (s.position(i)[0] >= length - dx / 2) front_arrival = T;
      }
    }
    p1.T.push_back(T);
    p2.T.push_back(T);
    p1.p.push_back(sph::wall_pressure(s, {length, sensor_z[0]}, into_fluid, reading) /
                   pressure_unit);
    p2.p.push_back(sph::wall_pressure(s, {length, sensor_z[1]}, into_fluid, reading) /
                   pressure_unit);
  };
  sample(solver);
  const auto failure = solver.run_until(o.t_end * time_unit, 10000000, sample);
  const double wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  std::printf(
      "buchner: %zu fluid + %zu wall particles (%s), tank %.4g m, dx = H/%d, alpha %g (walls x "
      "%g), c0 = %g "
      "sqrt(g H), %ld steps to T = %.3f (t = %.4f s), %.1f s wall\n",
      solver.fluid_count(), solver.boundary_count(), o.boundary.c_str(), double(length), o.per_h,
      o.alpha, o.wall_factor, o.c0_factor, solver.counters().steps, solver.time() / time_unit,
      solver.time(), wall_seconds);

  std::printf("highest fluid particle: z = %.2f m\n", double(highest));
  const std::filesystem::path out(o.out);
  const std::string csv_path = (out / "pressure.csv").string();
  std::ofstream csv(csv_path);
  csv << "# Wall pressure of the 2D dam break (Buchner 2002), dx = H/" << o.per_h << ", "
      << o.boundary << ", alpha " << o.alpha << " (walls x " << o.wall_factor
      << "), c0 = " << o.c0_factor << " sqrt(g H), H = " << H
      << " m: T = t sqrt(g/H), P = p/(rho0 g H) at z = 0.16 m (P1) "
      << "and 0.584 m (P2)\nT,P1,P2\n";
  for (std::size_t k = 0; k < p1.T.size(); ++k) {
    csv << p1.T[k] << ',' << p1.p[k] << ',' << p2.p[k] << '\n';
  }
  csv.close();
  if (!csv) {
    std::fprintf(stderr, "cannot write %s\n", csv_path.c_str());
    return 1;
  }
  std::printf("wrote %s (%zu rows)\n", csv_path.c_str(), p1.T.size());
  if (failure) {
    std::printf("unstable: %s\n", failure->message().c_str());
    return 1;
  }

  const std::string data_dir = SPH_BUCHNER_DATA_DIR;
  const buchner::Series measured1 = read_measured(data_dir + "/buchner2002_P1.csv");
  const buchner::Series measured2 = read_measured(data_dir + "/buchner2002_P2.csv");
  if (measured1.T.empty() || measured2.T.empty()) {
    std::printf("no measured series in %s: not compared\n", data_dir.c_str());
    return 0;
  }
  const std::vector<buchner::Target> targets =
      buchner::compare(p1, measured1, p2, measured2, double(solver.time() / time_unit));
  if (front_arrival) std::printf("  surge front at the far wall: T = %.3f\n", *front_arrival);
  const std::string targets_path = (out / "targets.csv").string();
  std::ofstream tf(targets_path);
  tf << "quantity,simulated,measured,difference,tolerance,met\n";
  std::printf("  %-42s %9s %9s %10s %9s\n", "quantity", "SPH", "measured", "difference",
              "tolerance");
  for (const auto& t : targets) {
    const char* met = !t.tolerance ? "-" : (t.met() ? "yes" : "no");
    tf << t.name << ',' << t.simulated << ',' << t.measured << ',' << t.difference() << ','
       << t.tolerance.value_or(NAN) << ',' << met << '\n';
    std::printf("  %-42s %9.3f %9.3f %+10.3f %9s %s\n", t.name.c_str(), t.simulated, t.measured,
                t.difference(),
                t.tolerance ? std::to_string(*t.tolerance).substr(0, 5).c_str() : "",
                t.tolerance ? (t.met() ? "met" : "NOT met") : "");
  }
  tf.close();
  if (!tf) {
    std::fprintf(stderr, "cannot write %s\n", targets_path.c_str());
    return 1;
  }
  std::printf("wrote %s\n", targets_path.c_str());

  const std::string png_path = (out / "pressure.png").string();
  examples::plot_with_gnuplot(
      "csv='" + csv_path + "'; data='" + data_dir + "'; png='" + png_path + "'",
      SPH_BUCHNER_PLOT_SCRIPT, {csv_path, data_dir}, png_path);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  const auto options = parse_options(argc, argv);
  if (const auto status = examples::exit_before_run(options, usage)) return *status;
  if (const auto status = examples::exit_unless_output_folder(options->out)) return *status;
  if (options->boundary == "dbc") return run<sph::DynamicBoundary<S>>(*options);
  return run<sph::ModifiedDynamicBoundary<S, D>>(*options);
}
