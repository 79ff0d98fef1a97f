// Solver benchmarks on the MARIN 3D dam-break particle set (examples/dambreak): Wendland C2,
// h = 1.3 dx, Tait, dynamic boundaries (two layers), sized by dx to N total particles.
//
//   build/bench/bench_solver                                        # default run, ~1.5 minutes
//   build/bench/bench_solver --benchmark_filter='rates/float/artificial/none/N:150000'
//   build/bench/bench_solver --benchmark_filter='N:1000000'         # the N = 1e6 cases (opt-in)
//   SPH_BENCH_LARGE=1 build/bench/bench_solver                      # everything, N = 1e6, 2e6 too
//   build/bench/bench_solver --benchmark_min_time=0.01              # quick functional run
//
// Benchmarks (names are family/scalar/.../N:<target N>/threads:<T>/real_time):
//   rates/<scalar>/<viscosity>/<xsph|none>     one solver.evaluate_rates(): pressure terms,
//                                              (SPS stress pass), fluid pass (density rate,
//                                              acceleration, XSPH drift), boundary pass
//   step/float/<integrator>/<viscosity>/xsph   one whole solver.step(): re-sort by cell plus
//                                              the integrator's stages (2 evaluations for
//                                              predictor-corrector and symplectic, 1 for Verlet)
//   step/float/symplectic/case13               the recommended composition's step (delta-SPH,
//                                              shifting, no viscosity, no XSPH), and with
//                                              -zero-terms-evaluated the same with alpha = 0
//                                              and XSPH epsilon = 0 computed
// Every time is wall-clock (UseRealTime), so the rates are per elapsed second.
//
// Counters:
//   fluid_evals_per_s     fluid particles x rate evaluations per second; one evaluation of a
//                         fluid particle is its full pass over its fluid and boundary
//                         neighbours (density rate and acceleration, XSPH drift when on)
//   particle_evals_per_s  the same over all particles; a boundary particle's pass is the
//                         continuity equation only (its density rate from fluid neighbours)
//   pairs_per_s           neighbour pairs within the support (self excluded) visited by fluid
//                         particles per second, from solver.counters().interactions
//   particle_steps_per_s  all particles x steps per second (step benchmarks only)
//   neighbours            mean such pairs per fluid particle and evaluation
//   bytes_per_particle    solver.bytes_per_particle() (solver + integrator arrays), not a rate
//   N, fluid, dx, threads the particle set and the OpenMP thread count
//
// The solver of a benchmark is built once (and advanced a few steps, on all threads, so the
// time step settles and the integrator's arrays exist) outside the timed loop and reused for
// its thread counts and for Google Benchmark's repeated runs; step benchmarks keep advancing
// the same dam break (a few hundred steps in all, a few milliseconds of physical time).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#ifdef _OPENMP
#include <omp.h>
#endif

// The scene builder of the example and its MARIN scene file (examples/dambreak/marin.toml).
#include "../examples/dambreak/setup.hpp"

namespace {

constexpr int D = 3;
constexpr int kWarmupSteps = 5;

int hardware_threads() {
#ifdef _OPENMP
  return omp_get_num_procs();
#else
  return 1;
#endif
}

void set_threads(int n) {
#ifdef _OPENMP
  omp_set_num_threads(n);
#else
  (void)n;
#endif
}

/// The MARIN scene, read once.
const dambreak::Scene& marin_scene() {
  static const dambreak::Scene scene = dambreak::read_scene(SPH_DAMBREAK_DIR "/marin.toml");
  return scene;
}

/// Spacing giving about n particles in total (fluid + boundary), computed once per n.
double dx_for(long n) {
  static std::map<long, double> memo;
  auto it = memo.find(n);
  if (it == memo.end())
    it = memo.emplace(n, dambreak::dx_for_particles(marin_scene(), double(n))).first;
  return it->second;
}

/// The example's MARIN particle set (built in float, as the example does), in scalar S; with
/// ghost_nodes, as sph-dambreak --boundary mdbc builds it.
template <class S>
sph::InitialParticles<S, D> marin(double dx, bool ghost_nodes) {
  const auto& sc = marin_scene();
  const float h = 1.3f * float(dx);
  const auto f = dambreak::scene_particles(
      sc, float(dx), sph::Tait<float>(float(sc.rho0), float(sc.sound_speed())),
      dambreak::wall_layers(sc, float(dx), h, ghost_nodes), 0.0f, ghost_nodes);
  if constexpr (std::is_same_v<S, float>) {
    return f;
  } else {
    sph::InitialParticles<S, D> out;
    for (const auto& p : f.fluid) out.fluid.push_back(p.template cast<S>());
    for (const auto& p : f.boundary) out.boundary.push_back(p.template cast<S>());
    for (float r : f.fluid_density) out.fluid_density.push_back(S(r));
    for (float r : f.boundary_density) out.boundary_density.push_back(S(r));
    for (const auto& o : f.boundary_ghost_offset) {
      out.boundary_ghost_offset.push_back(o.template cast<S>());
    }
    return out;
  }
}

template <class S, class Visc, class Integ, class Transport, class Shifting = sph::NoShifting,
          class Boundary = sph::DynamicBoundary<S>, class Tensile = sph::NoTensileCorrection,
          class Density = sph::NoDensityTreatment>
using SolverT = sph::Solver<S, D, sph::WendlandC2<S, D>, sph::Tait<S>, Visc, Density, Integ,
                            Boundary, Transport, Shifting, Tensile>;

/// The run-time coefficients of a benchmark's composition: the paper's by default; the
/// recommended case 13 has alpha = 0 and no XSPH.
struct Coefficients {
  double alpha = 0.1;  ///< artificial viscosity
  double xsph = 0.5;   ///< XSPH epsilon
};

/// The solver as run_scene / run_with_integrator compose it (alpha and XSPH eps from k,
/// nu = 1e-6 m^2/s, delta-SPH 0.1, courant 0.2, the example's domain).
template <class Solver>
Solver* make_solver(double dx_d, const Coefficients& k) {
  using S = typename Solver::scalar_type;
  using Visc = std::remove_cvref_t<decltype(std::declval<Solver>().components().viscosity)>;
  using Integ = std::remove_cvref_t<decltype(std::declval<Solver>().components().integrator)>;
  using Transport = std::remove_cvref_t<decltype(std::declval<Solver>().components().transport)>;
  using Shifting = std::remove_cvref_t<decltype(std::declval<Solver>().components().shifting)>;
  using Boundary = std::remove_cvref_t<decltype(std::declval<Solver>().components().boundary)>;
  using Tensile = std::remove_cvref_t<decltype(std::declval<Solver>().components().tensile)>;
  using Density = std::remove_cvref_t<decltype(std::declval<Solver>().components().density)>;
  using Vector = sph::Vec<S, D>;
  const S dx = S(dx_d), h = S(1.3) * dx;
  const auto& sc = marin_scene();
  const S c0 = S(sc.sound_speed());
  const S rho0 = S(sc.rho0);
  const sph::Tait<S> eos(rho0, c0);
  sph::SolverParameters<S, D> par;
  par.dx = dx;
  par.h = h;
  par.rho0 = rho0;
  par.c0 = c0;
  par.gravity = Vector(0, 0, S(-sc.g));
  par.courant = S(0.2);
  const S margin = S(4) * h;
  par.domain.lo = Vector(-margin, -margin, -margin);
  par.domain.hi = Vector(S(sc.tank[0]) + margin, S(sc.tank[1]) + margin, S(1.6 * sc.tank[2]));
  Visc visc = [&] {
    if constexpr (Visc::uses_sps) {
      return Visc({.nu0 = S(1e-6), .h = h, .dl = dx});
    } else if constexpr (Visc::has_pi) {
      return Visc({.alpha = S(k.alpha), .h = h, .c0 = c0});
    } else {
      return Visc{};
    }
  }();
  Density density = [&] {
    if constexpr (Density::diffuses) {
      return Density({.delta = S(0.1), .h = h, .c0 = c0, .rho0 = rho0, .g = S(sc.g)});
    } else {
      return Density{};
    }
  }();
  Transport transport = [&] {
    if constexpr (Transport::enabled) {
      return Transport(S(k.xsph));
    } else {
      return Transport{};
    }
  }();
  Shifting shifting = [&] {
    if constexpr (Shifting::enabled) {
      return Shifting({.h = h});
    } else {
      return Shifting{};
    }
  }();
  Boundary boundary = [&] {
    if constexpr (Solver::uses_ghost_nodes) {
      return Boundary({.rho0 = rho0});
    } else {
      return Boundary(rho0);
    }
  }();
  Tensile tensile = [&] {
    if constexpr (Tensile::enabled) {
      return Tensile({.w_dx = sph::WendlandC2<S, D>(h).w(dx)});
    } else {
      return Tensile{};
    }
  }();
  typename Solver::ComponentsType comp{sph::WendlandC2<S, D>(h),
                                       eos,
                                       visc,
                                       density,
                                       Integ{},
                                       boundary,
                                       transport,
                                       shifting,
                                       tensile};
  return new Solver(std::move(comp), par, marin<S>(dx_d, Solver::uses_ghost_nodes));
}

/// One solver alive at a time, kept while consecutive benchmarks share its key (family and N).
template <class Solver>
Solver* cached_solver(const std::string& key, long n, const Coefficients& k, std::string& error) {
  static std::string held_key;
  static std::shared_ptr<void> held;
  static std::string held_error;
  if (held_key != key) {
    held.reset();
    held_key = key;
    held_error.clear();
    set_threads(hardware_threads());
    auto* s = make_solver<Solver>(dx_for(n), k);
    held = std::shared_ptr<void>(s, [](void* p) { delete static_cast<Solver*>(p); });
    for (int k = 0; k < kWarmupSteps && held_error.empty(); ++k) {
      if (auto fail = s->step()) held_error = fail->message();
    }
  }
  error = held_error;
  return static_cast<Solver*>(held.get());
}

template <class Solver>
void report(benchmark::State& state, const Solver& s, const sph::SolverCounters& before,
            int threads, bool steps) {
  using benchmark::Counter;
  const auto& after = s.counters();
  const double evals = double(after.evaluations - before.evaluations);
  const double nf = double(s.fluid_count()), n = double(s.size());
  const double pairs = after.interactions - before.interactions;
  state.counters["fluid_evals_per_s"] = Counter(evals * nf, Counter::kIsRate);
  state.counters["particle_evals_per_s"] = Counter(evals * n, Counter::kIsRate);
  state.counters["pairs_per_s"] = Counter(pairs, Counter::kIsRate);
  if (steps) {
    state.counters["particle_steps_per_s"] =
        Counter(double(after.steps - before.steps) * n, Counter::kIsRate);
  }
  state.counters["neighbours"] = evals > 0 ? pairs / (evals * nf) : 0.0;
  state.counters["bytes_per_particle"] = s.bytes_per_particle();
  state.counters["N"] = n;
  state.counters["fluid"] = nf;
  state.counters["dx"] = double(s.parameters().dx);
  state.counters["threads"] = threads;
}

/// (a) The interaction loop: one evaluate_rates() per iteration.
template <class S, class Visc, class Transport>
void BM_Rates(benchmark::State& state, std::string family, Coefficients k) {
  using Solver = SolverT<S, Visc, sph::Symplectic<S, D>, Transport>;
  const long n = long(state.range(0));
  const int threads = int(state.range(1));
  std::string error;
  Solver* s = cached_solver<Solver>(family + "/" + std::to_string(n), n, k, error);
  if (!error.empty()) {
    state.SkipWithError(("warm-up failed: " + error).c_str());
    for (auto _ : state) {
    }
    return;
  }
  set_threads(threads);
  s->evaluate_rates();  // first touch at this thread count
  const sph::SolverCounters before = s->counters();
  for (auto _ : state) {
    s->evaluate_rates();
    benchmark::ClobberMemory();
  }
  report(state, *s, before, threads, false);
}

/// (b) One whole time step per iteration (with Shifting: the shifting pass's price; with
/// Boundary = ModifiedDynamicBoundary: the ghost-node pass's, against the boundary pass; with
/// Tensile: the tensile correction's, in the pair loop).
template <class S, class Visc, class Integ, class Transport, class Shifting = sph::NoShifting,
          class Boundary = sph::DynamicBoundary<S>, class Tensile = sph::NoTensileCorrection,
          class Density = sph::NoDensityTreatment>
void BM_Step(benchmark::State& state, std::string family, Coefficients k) {
  using Solver = SolverT<S, Visc, Integ, Transport, Shifting, Boundary, Tensile, Density>;
  const long n = long(state.range(0));
  const int threads = int(state.range(1));
  std::string error;
  Solver* s = cached_solver<Solver>(family + "/" + std::to_string(n), n, k, error);
  if (!error.empty()) {
    state.SkipWithError(("warm-up failed: " + error).c_str());
    for (auto _ : state) {
    }
    return;
  }
  set_threads(threads);
  const sph::SolverCounters before = s->counters();
  for (auto _ : state) {
    if (auto fail = s->step()) {
      state.SkipWithError(fail->message().c_str());
      break;
    }
  }
  report(state, *s, before, threads, true);
}

template <class F>
void add(const std::string& name, F fn, const std::vector<long>& sizes, Coefficients k = {}) {
  auto* b = benchmark::RegisterBenchmark(name.c_str(), fn, name, k);
  b->ArgNames({"N", "threads"})->UseRealTime()->Unit(benchmark::kMillisecond);
  for (long n : sizes) {
    b->Args({n, 1});
    if (hardware_threads() >= 2) b->Args({n, 2});
  }
}

void register_all(bool large) {
  using sph::ArtificialViscosity;
  using sph::LaminarSpsViscosity;
  using sph::NoXsph;
  using sph::Xsph;
  std::vector<long> sweep{10'000, 30'000, 100'000, 150'000, 300'000};
  if (large) sweep.insert(sweep.end(), {1'000'000, 2'000'000});
  std::vector<long> headline{150'000};
  if (large) headline.push_back(1'000'000);

  // (a) the interaction loop
  add("rates/float/artificial/none", BM_Rates<float, ArtificialViscosity<float>, NoXsph>, sweep);
  add("rates/float/artificial/xsph", BM_Rates<float, ArtificialViscosity<float>, Xsph<float>>,
      sweep);
  add("rates/double/artificial/none", BM_Rates<double, ArtificialViscosity<double>, NoXsph>,
      headline);
  add("rates/float/laminar+sps/xsph", BM_Rates<float, LaminarSpsViscosity<float>, Xsph<float>>,
      sweep);
  add("rates/double/laminar+sps/xsph",
      BM_Rates<double, LaminarSpsViscosity<double>, Xsph<double>>, headline);
  // (b) whole steps
  add("step/float/predictor-corrector/artificial/xsph",
      BM_Step<float, ArtificialViscosity<float>, sph::PredictorCorrector<float, D>, Xsph<float>>,
      sweep);
  add("step/float/verlet/artificial/xsph",
      BM_Step<float, ArtificialViscosity<float>, sph::Verlet<float, D>, Xsph<float>>, sweep);
  add("step/float/symplectic/artificial/xsph",
      BM_Step<float, ArtificialViscosity<float>, sph::Symplectic<float, D>, Xsph<float>>, sweep);
  add("step/float/symplectic/artificial/xsph/fickian-shifting",
      BM_Step<float, ArtificialViscosity<float>, sph::Symplectic<float, D>, Xsph<float>,
              sph::FickianShifting<float, D>>,
      headline);
  add("step/float/symplectic/artificial/xsph/mdbc",
      BM_Step<float, ArtificialViscosity<float>, sph::Symplectic<float, D>, Xsph<float>,
              sph::NoShifting, sph::ModifiedDynamicBoundary<float, D>>,
      headline);
  add("step/float/symplectic/artificial/xsph/fickian-shifting+mdbc",
      BM_Step<float, ArtificialViscosity<float>, sph::Symplectic<float, D>, Xsph<float>,
              sph::FickianShifting<float, D>, sph::ModifiedDynamicBoundary<float, D>>,
      headline);
  add("step/float/symplectic/artificial/xsph/tensile",
      BM_Step<float, ArtificialViscosity<float>, sph::Symplectic<float, D>, Xsph<float>,
              sph::NoShifting, sph::DynamicBoundary<float>, sph::TensileCorrection<float>>,
      headline);
  add("step/float/symplectic/artificial/none",
      BM_Step<float, ArtificialViscosity<float>, sph::Symplectic<float, D>, NoXsph>, headline);
  add("step/float/symplectic/laminar+sps/xsph",
      BM_Step<float, LaminarSpsViscosity<float>, sph::Symplectic<float, D>, Xsph<float>>, sweep);
  // the recommended composition (sph-dambreak --case 13): symplectic, delta-SPH, Fickian
  // shifting, no viscosity, no XSPH; and the same equations with the zero terms evaluated, as
  // the example composed it before NoViscosity (alpha = 0, XSPH epsilon = 0)
  using Case13Density = sph::DeltaSph<float>;
  using Shift = sph::FickianShifting<float, D>;
  add("step/float/symplectic/case13",
      BM_Step<float, sph::NoViscosity<float>, sph::Symplectic<float, D>, NoXsph, Shift,
              sph::DynamicBoundary<float>, sph::NoTensileCorrection, Case13Density>,
      headline);
  add("step/float/symplectic/case13-zero-terms-evaluated",
      BM_Step<float, ArtificialViscosity<float>, sph::Symplectic<float, D>, Xsph<float>, Shift,
              sph::DynamicBoundary<float>, sph::NoTensileCorrection, Case13Density>,
      headline, {.alpha = 0, .xsph = 0});
}

}  // namespace

int main(int argc, char** argv) {
  // N = 1e6 is opt-in: SPH_BENCH_LARGE=1, or a --benchmark_filter that names 1000000.
  bool large = false;
  if (const char* env = std::getenv("SPH_BENCH_LARGE")) large = std::strcmp(env, "0") != 0;
  for (int k = 1; k < argc; ++k) {
    const char* a = argv[k];
    if (std::strncmp(a, "--benchmark_filter=", 19) == 0 &&
        (std::strstr(a, "1000000") || std::strstr(a, "2000000"))) {
      large = true;
    }
  }
  register_all(large);
  benchmark::AddCustomContext("sph_version", sph::version_string);
  benchmark::AddCustomContext("scene",
                              "MARIN 3D dam break (examples/dambreak), Wendland C2, "
                              "h = 1.3 dx, Tait, dynamic boundaries, 2 layers (mdbc: 3)");
  benchmark::AddCustomContext("omp_procs", std::to_string(hardware_threads()));
#if defined(__AVX512F__)
  benchmark::AddCustomContext("compaction", "AVX-512 compress (float), scalar (double)");
#else
  benchmark::AddCustomContext("compaction", "scalar");
#endif
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
