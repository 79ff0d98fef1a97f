/// Compile-time tests of the component concepts the solver is composed from: sph::Viscosity
/// (and SpsViscosity), sph::DensityTreatment (DensityFilter, DensityDiffusion),
/// sph::BoundaryTreatment, sph::TransportCorrection, sph::ParticleShifting, sph::TensileTreatment,
/// sph::IntegrableSystem and sph::Integrator. For each, a minimal user type that models it, one
/// that does not, and the library's types; then a solver composed only of user components runs a
/// few steps.
#include <doctest/doctest.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <sph/sph.hpp>
#include <utility>
#include <vector>

namespace {

// ---- Viscosity ----

/// No viscosity at all: the smallest model of sph::Viscosity.
struct InviscidUser {
  using scalar_type = double;
  static constexpr bool has_pi = false;
  static constexpr bool has_lambda = false;
  static constexpr bool uses_sps = false;
  static constexpr const char* name = "inviscid";
  sph::ViscousTerms<double> terms(const sph::PairState<double>&) const { return {0.0, 0.0}; }
  double kinematic_viscosity() const { return 0.0; }
};

/// Lacks kinematic_viscosity() (the solver needs it for the viscous time-step limit).
struct ViscosityWithoutNu {
  using scalar_type = double;
  static constexpr bool has_pi = false;
  static constexpr bool has_lambda = false;
  static constexpr bool uses_sps = false;
  sph::ViscousTerms<double> terms(const sph::PairState<double>&) const { return {0.0, 0.0}; }
};

/// terms() in float although scalar_type is double.
struct ViscosityWrongPrecision {
  using scalar_type = double;
  static constexpr bool has_pi = true;
  static constexpr bool has_lambda = false;
  static constexpr bool uses_sps = false;
  sph::ViscousTerms<float> terms(const sph::PairState<double>&) const { return {0.0f, 0.0f}; }
  double kinematic_viscosity() const { return 0.0; }
};

/// InviscidUser that names its own viscosity for fluid-boundary pairs: a minimal WallViscosity.
struct InviscidWithWallUser : InviscidUser {
  InviscidWithWallUser wall_viscosity() const { return *this; }
};

/// wall_viscosity() of another type than its own.
struct WallViscosityOfOtherType : InviscidUser {
  InviscidUser wall_viscosity() const { return {}; }
};

static_assert(sph::Viscosity<InviscidUser>, "a minimal user viscosity must model Viscosity");
static_assert(sph::WallViscosity<InviscidWithWallUser>,
              "a viscosity with wall_viscosity() models WallViscosity");
static_assert(!sph::WallViscosity<InviscidUser>, "without wall_viscosity() it is no WallViscosity");
static_assert(!sph::WallViscosity<WallViscosityOfOtherType>,
              "wall_viscosity() must return the viscosity's own type");
static_assert(sph::WallViscosity<sph::ArtificialViscosity<float>>,
              "ArtificialViscosity has its wall_factor");
static_assert(!sph::WallViscosity<sph::LaminarViscosity<double>>,
              "LaminarViscosity treats walls like fluid");
static_assert(sph::Viscosity<sph::NoViscosity<float>> && !sph::NoViscosity<float>::has_pi &&
                  !sph::NoViscosity<float>::has_lambda,
              "NoViscosity models Viscosity and adds no term to the loop");
static_assert(!sph::Viscosity<ViscosityWithoutNu>, "kinematic_viscosity() is required");
static_assert(!sph::Viscosity<ViscosityWrongPrecision>,
              "terms() must return ViscousTerms<scalar_type>");
static_assert(!sph::Viscosity<int>, "int is not a viscosity");
static_assert(sph::Viscosity<sph::ArtificialViscosity<double>>,
              "ArtificialViscosity<double> models Viscosity");
static_assert(sph::Viscosity<sph::ArtificialViscosity<float>>,
              "ArtificialViscosity<float> models Viscosity");
static_assert(sph::Viscosity<sph::LaminarViscosity<double>>, "LaminarViscosity models Viscosity");
static_assert(sph::Viscosity<sph::LaminarSpsViscosity<float>>,
              "LaminarSpsViscosity models Viscosity");
static_assert(sph::SpsViscosity<sph::LaminarSpsViscosity<double>, 2>,
              "LaminarSpsViscosity has a 2D SPS closure");
static_assert(sph::SpsViscosity<sph::LaminarSpsViscosity<double>, 3>,
              "LaminarSpsViscosity has a 3D SPS closure");
static_assert(!sph::SpsViscosity<sph::LaminarViscosity<double>, 3>,
              "LaminarViscosity has no SPS closure");
static_assert(!sph::SpsViscosity<InviscidUser, 2>,
              "a viscosity with uses_sps == false is not an SPS viscosity");

// ---- DensityTreatment, DensityFilter, DensityDiffusion ----

struct PlainDensityUser {
  static constexpr bool reinitialises = false;
  static constexpr bool diffuses = false;
  static constexpr const char* name = "plain";
};

/// A Shepard filter every step, written by a user: its own sums, its own density.
struct EveryStepShepardUser {
  static constexpr bool reinitialises = true;
  static constexpr bool diffuses = false;
  static constexpr const char* name = "shepard every step";
  int period() const { return 1; }
  template <int D>
  struct Sums {
    double mass_w = 0, volume_w = 0;
  };
  template <int D>
  void add(Sums<D>& s, const sph::FilterPair<D>& p) const {
    s.mass_w += p.mass * p.w;
    s.volume_w += p.volume * p.w;
  }
  template <int D>
  sph::FilteredDensity density(const Sums<D>& s, double) const {
    return {s.mass_w / s.volume_w};
  }
};

/// Sums only in 3D: a filter for 3D solvers, not for 2D ones.
struct ThreeDimensionalFilter {
  static constexpr bool reinitialises = true;
  static constexpr bool diffuses = false;
  static constexpr const char* name = "3D only";
  int period() const { return 30; }
  template <int D>
  requires(D == 3) struct Sums {
    double mass_w = 0;
  };
  void add(Sums<3>& s, const sph::FilterPair<3>& p) const { s.mass_w += p.mass * p.w; }
  sph::FilteredDensity density(const Sums<3>& s, double) const { return {s.mass_w}; }
};

/// period() and sums, but no density(sums, rho).
struct FilterWithoutDensity {
  static constexpr bool reinitialises = true;
  static constexpr bool diffuses = false;
  static constexpr const char* name = "no density";
  int period() const { return 30; }
  template <int D>
  struct Sums {};
  template <int D>
  void add(Sums<D>&, const sph::FilterPair<D>&) const {}
};

/// A density diffusion term: rate() is the contribution of b divided by m_b.
struct DiffusionUser {
  using scalar_type = double;
  static constexpr bool reinitialises = false;
  static constexpr bool diffuses = true;
  static constexpr const char* name = "diffusion";
  double rate(const sph::DiffusionPair<double>& p) const {
    return 1e-3 * (p.rho_a - p.rho_b) * p.fac;
  }
};

/// No name.
struct DensityWithoutName {
  static constexpr bool reinitialises = false;
  static constexpr bool diffuses = false;
};

/// Says it re-initialises, has the sums, but no period().
struct FilterWithoutPeriod : EveryStepShepardUser {
  int period() = delete;
};

/// Has a filter's members but does not re-initialise: not a filter.
struct NotReinitialising : EveryStepShepardUser {
  static constexpr bool reinitialises = false;
};

/// rate() in float although scalar_type is double.
struct DiffusionWrongPrecision {
  using scalar_type = double;
  static constexpr bool reinitialises = false;
  static constexpr bool diffuses = true;
  static constexpr const char* name = "float diffusion";
  float rate(const sph::DiffusionPair<double>&) const { return 0.0f; }
};

static_assert(sph::DensityTreatment<PlainDensityUser>,
              "a minimal user density treatment must model DensityTreatment");
static_assert(sph::DensityFilter<EveryStepShepardUser, 2>,
              "a user filter must model DensityFilter in 2D");
static_assert(sph::DensityFilter<EveryStepShepardUser, 3>,
              "a user filter must model DensityFilter in 3D");
static_assert(sph::DensityFilter<ThreeDimensionalFilter, 3> &&
                  !sph::DensityFilter<ThreeDimensionalFilter, 2>,
              "a filter with 3D sums only is a 3D filter only");
static_assert(!sph::DensityFilter<FilterWithoutDensity, 3>, "a filter needs density(sums, rho)");
static_assert(sph::DensityDiffusion<DiffusionUser>,
              "a user diffusion term must model DensityDiffusion");
static_assert(!sph::DensityTreatment<DensityWithoutName>, "name is required");
static_assert(!sph::DensityFilter<FilterWithoutPeriod, 3>, "a filter needs period()");
static_assert(!sph::DensityFilter<NotReinitialising, 3>, "a filter must re-initialise");
static_assert(!sph::DensityDiffusion<DiffusionWrongPrecision>, "rate() must return scalar_type");
static_assert(!sph::DensityDiffusion<EveryStepShepardUser>, "a filter is not a diffusion term");
static_assert(!sph::DensityFilter<DiffusionUser, 3>, "a diffusion term is not a filter");
static_assert(sph::DensityTreatment<sph::NoDensityTreatment>,
              "NoDensityTreatment models DensityTreatment");
static_assert(!sph::DensityFilter<sph::NoDensityTreatment, 3>,
              "NoDensityTreatment is not a filter");
static_assert(!sph::DensityDiffusion<sph::NoDensityTreatment>,
              "NoDensityTreatment is not a diffusion term");
static_assert(sph::DensityFilter<sph::ShepardFilter, 2> &&
                  sph::DensityFilter<sph::ShepardFilter, 3>,
              "ShepardFilter models DensityFilter");
static_assert(sph::DensityFilter<sph::MlsFilter, 2> && sph::DensityFilter<sph::MlsFilter, 3>,
              "MlsFilter models DensityFilter");
static_assert(sph::DensityDiffusion<sph::DeltaSph<double>>,
              "DeltaSph<double> models DensityDiffusion");
static_assert(sph::DensityDiffusion<sph::DeltaSph<float>>,
              "DeltaSph<float> models DensityDiffusion");
static_assert(!sph::DensityFilter<sph::DeltaSph<double>, 3>, "DeltaSph is not a filter");

// ---- BoundaryTreatment ----

/// Boundary particles frozen at rho0 (p = 0): they keep fluid out only through the kernel sums.
struct FrozenBoundaryUser {
  using scalar_type = double;
  static constexpr bool evolves_density = false;
  static constexpr const char* name = "frozen";
  double admissible_density(double) const { return 1000.0; }
};

/// No evolves_density.
struct BoundaryWithoutTrait {
  using scalar_type = double;
  static constexpr const char* name = "incomplete";
  double admissible_density(double rho) const { return rho; }
};

/// Evolves density but says not how (no density_rate).
struct EvolvingBoundaryWithoutRate {
  using scalar_type = double;
  static constexpr bool evolves_density = true;
  static constexpr const char* name = "no rate";
  double admissible_density(double rho) const { return rho; }
};

/// Dynamic boundary particles at half the continuity rate, written by a user.
struct HalfRateBoundaryUser {
  using scalar_type = double;
  static constexpr bool evolves_density = true;
  static constexpr const char* name = "half rate";
  double admissible_density(double rho) const { return rho; }
  double density_rate(const sph::BoundaryPair<double>& p) const { return 0.5 * p.fac * p.vr; }
};

/// An integer scalar type.
struct IntegerBoundary {
  using scalar_type = int;
  static constexpr bool evolves_density = true;
  static constexpr const char* name = "integer";
  int admissible_density(int rho) const { return rho; }
};

static_assert(sph::BoundaryTreatment<FrozenBoundaryUser>,
              "a minimal user boundary must model BoundaryTreatment");
static_assert(!sph::BoundaryTreatment<BoundaryWithoutTrait>, "evolves_density is required");
static_assert(!sph::BoundaryTreatment<IntegerBoundary>, "scalar_type must be floating point");
static_assert(!sph::BoundaryTreatment<EvolvingBoundaryWithoutRate>,
              "a boundary that evolves density needs density_rate()");
static_assert(sph::BoundaryTreatment<HalfRateBoundaryUser>,
              "a user boundary with its own density rate models BoundaryTreatment");
static_assert(sph::BoundaryTreatment<sph::DynamicBoundary<double>>,
              "DynamicBoundary<double> models BoundaryTreatment");
static_assert(sph::BoundaryTreatment<sph::DynamicBoundary<float>>,
              "DynamicBoundary<float> models BoundaryTreatment");

/// A boundary that takes the Shepard density of its ghost node, written by a user.
struct ShepardGhostBoundaryUser {
  using scalar_type = double;
  static constexpr bool evolves_density = false;
  static constexpr bool interpolates_density = true;
  static constexpr const char* name = "Shepard ghost";
  double admissible_density(double rho) const { return rho; }
  double density(const sph::GhostSums<double, 2>& g, const sph::Vec<double, 2>&) const {
    return g.moments(0, 0) > 0 ? g.mass[0] / g.moments(0, 0) : 1000.0;
  }
};

/// Says it interpolates, but has no density(sums, to_particle).
struct InterpolatingWithoutDensity {
  using scalar_type = double;
  static constexpr bool evolves_density = false;
  static constexpr bool interpolates_density = true;
  static constexpr const char* name = "no density";
  double admissible_density(double rho) const { return rho; }
};

/// Both evolves and interpolates its density: one source of density only.
struct EvolvingAndInterpolating {
  using scalar_type = double;
  static constexpr bool evolves_density = true;
  static constexpr bool interpolates_density = true;
  static constexpr const char* name = "both";
  double admissible_density(double rho) const { return rho; }
  double density_rate(const sph::BoundaryPair<double>& p) const { return p.fac * p.vr; }
  double density(const sph::GhostSums<double, 2>&, const sph::Vec<double, 2>&) const {
    return 1000.0;
  }
};

static_assert(sph::InterpolatingBoundary<ShepardGhostBoundaryUser, 2>,
              "a user boundary with density(sums, to_particle) models InterpolatingBoundary");
static_assert(sph::BoundaryFor<ShepardGhostBoundaryUser, 2>,
              "a 2D interpolating user boundary can run in a 2D solver");
static_assert(!sph::BoundaryFor<ShepardGhostBoundaryUser, 3>,
              "a 2D interpolating boundary cannot run in a 3D solver");
static_assert(sph::BoundaryTreatment<InterpolatingWithoutDensity> &&
                  !sph::BoundaryFor<InterpolatingWithoutDensity, 2>,
              "a boundary that interpolates needs density(sums, to_particle)");
static_assert(!sph::BoundaryTreatment<EvolvingAndInterpolating>,
              "a boundary must not both evolve and interpolate its density");
static_assert(sph::BoundaryFor<sph::DynamicBoundary<float>, 3>,
              "DynamicBoundary runs in a solver of any dimension");
static_assert(sph::BoundaryFor<sph::ModifiedDynamicBoundary<double, 2>, 2> &&
                  sph::BoundaryFor<sph::ModifiedDynamicBoundary<float, 3>, 3>,
              "ModifiedDynamicBoundary<S, D> runs in a D-dimensional solver");
static_assert(!sph::BoundaryFor<sph::ModifiedDynamicBoundary<double, 2>, 3>,
              "ModifiedDynamicBoundary<S, 2> does not run in a 3D solver");

// ---- TransportCorrection ----

/// XSPH with eps = 0.25 and the plain mean W_ab / rho_b as weight, written by a user.
struct QuarterXsphUser {
  using scalar_type = double;
  static constexpr bool enabled = true;
  static constexpr const char* name = "xsph 0.25";
  double pair_weight(double w_ab, double, double rho_b) const { return w_ab / rho_b; }
  double drift(double v, double mass, double sum) const { return v + 0.25 * mass * sum; }
};

/// Enabled, with a weight but no drift(v, m, sum).
struct TransportWithoutDrift {
  using scalar_type = double;
  static constexpr bool enabled = true;
  static constexpr const char* name = "no drift";
  double pair_weight(double w_ab, double, double) const { return w_ab; }
};

/// Disabled: needs no terms at all.
struct DisabledTransportUser {
  static constexpr bool enabled = false;
  static constexpr const char* name = "off";
};

static_assert(sph::TransportCorrection<QuarterXsphUser>,
              "a minimal user transport must model TransportCorrection");
static_assert(!sph::TransportCorrection<TransportWithoutDrift>,
              "an enabled transport needs drift()");
static_assert(sph::TransportCorrection<DisabledTransportUser>,
              "a disabled transport needs no terms");
static_assert(sph::TransportCorrection<sph::NoXsph>, "NoXsph models TransportCorrection");
static_assert(sph::TransportCorrection<sph::Xsph<double>>,
              "Xsph<double> models TransportCorrection");
static_assert(sph::TransportCorrection<sph::Xsph<float>>, "Xsph<float> models TransportCorrection");

// ---- ParticleShifting ----

/// Shifting by a fixed fraction of h along -grad C wherever the support is full, written by a
/// user (as Xu et al. 2009 shift by a fixed magnitude).
struct FixedShiftUser {
  using scalar_type = double;
  static constexpr int dimension = 2;
  static constexpr bool enabled = true;
  static constexpr const char* name = "fixed";
  explicit FixedShiftUser(double h = 0.013) : h_(h) {}
  double h() const { return h_; }
  sph::Vec<double, 2> displacement(const sph::ShiftSums<double, 2>& sums, double, double) const {
    const double g = sums.grad_c.norm();
    return sums.div_r > 1.9 && g > 0 ? sph::Vec<double, 2>(-0.001 * h_ * sums.grad_c / g)
                                     : sph::Vec<double, 2>::Zero();
  }
  double h_;
};

/// Enabled, with a displacement but no h() the solver could check.
struct ShiftWithoutH {
  using scalar_type = double;
  static constexpr int dimension = 2;
  static constexpr bool enabled = true;
  static constexpr const char* name = "no h";
  sph::Vec<double, 2> displacement(const sph::ShiftSums<double, 2>&, double, double) const {
    return sph::Vec<double, 2>::Zero();
  }
};

static_assert(sph::ParticleShifting<FixedShiftUser, 2>,
              "a minimal user shifting law must model ParticleShifting");
static_assert(!sph::ParticleShifting<FixedShiftUser, 3>,
              "a 2D shifting law does not model ParticleShifting in 3D");
static_assert(!sph::ParticleShifting<ShiftWithoutH, 2>, "an enabled shifting law needs h()");
static_assert(sph::ParticleShifting<sph::NoShifting, 3>, "NoShifting models ParticleShifting");
static_assert(sph::ParticleShifting<sph::FickianShifting<float, 3>, 3>,
              "FickianShifting<float, 3> models ParticleShifting in 3D");

// ---- TensileTreatment ----

/// A constant short-range repulsion added to every pair, written by a user (the simplest
/// artificial pressure: R f^n with R fixed).
struct ConstantRepulsionUser {
  using scalar_type = double;
  static constexpr bool enabled = true;
  static constexpr const char* name = "constant repulsion";
  double w_dx = 1;
  double reference_kernel_value() const { return w_dx; }
  double pair_term(double, double, double w) const { return 1e-3 * (w / w_dx) * (w / w_dx); }
};

/// Enabled, with a pair term but no reference kernel value the solver could check.
struct RepulsionWithoutReference {
  using scalar_type = double;
  static constexpr bool enabled = true;
  static constexpr const char* name = "no reference";
  double pair_term(double, double, double) const { return 0; }
};

static_assert(sph::TensileTreatment<ConstantRepulsionUser>,
              "a minimal user tensile term must model TensileTreatment");
static_assert(!sph::TensileTreatment<RepulsionWithoutReference>,
              "an enabled tensile term needs reference_kernel_value()");
static_assert(sph::TensileTreatment<sph::NoTensileCorrection>,
              "NoTensileCorrection models TensileTreatment");
static_assert(sph::TensileTreatment<sph::TensileCorrection<float>>,
              "TensileCorrection<float> models TensileTreatment");

// ---- IntegrableSystem and Integrator ----

/// One free particle in 1D: the smallest model of IntegrableSystem.
struct FreeParticleUser {
  using scalar_type = double;
  static constexpr int dimension = 1;
  double x_ = 0, v_ = 1, a_ = 0, rho_ = 1000, drho_ = 0;
  std::pair<std::size_t, std::size_t> moving() const { return {0, 1}; }
  std::pair<std::size_t, std::size_t> evolving() const { return {0, 1}; }
  double* x(int) { return &x_; }
  double* v(int) { return &v_; }
  double* a(int) { return &a_; }
  double* drift(int) { return &v_; }
  double* rho() { return &rho_; }
  double* drho() { return &drho_; }
  void evaluate_rates() {}
  double time_step() const { return 0.1; }
};

/// No drift(d).
struct SystemWithoutDrift {
  using scalar_type = double;
  static constexpr int dimension = 1;
  double s_ = 0;
  std::pair<std::size_t, std::size_t> moving() const { return {0, 1}; }
  std::pair<std::size_t, std::size_t> evolving() const { return {0, 1}; }
  double* x(int) { return &s_; }
  double* v(int) { return &s_; }
  double* a(int) { return &s_; }
  double* rho() { return &s_; }
  double* drho() { return &s_; }
  void evaluate_rates() {}
  double time_step() const { return 0.1; }
};

/// time_step() in float although scalar_type is double.
struct SystemWrongTimeStep : FreeParticleUser {
  float time_step() const { return 0.1f; }
};

/// Explicit Euler, first order: the smallest model of Integrator.
template <class S, int D>
struct EulerUser {
  static constexpr int evaluations_per_step = 1;
  template <sph::IntegrableSystem Sys>
  S step(Sys& sys) {
    sys.evaluate_rates();
    const S dt = sys.time_step();
    const auto mov = sys.moving();
    const auto evo = sys.evolving();
    for (int d = 0; d < D; ++d) {
      S *x = sys.x(d), *v = sys.v(d), *a = sys.a(d), *V = sys.drift(d);
      for (std::size_t i = mov.first; i < mov.second; ++i) {
        x[i] += dt * V[i];
        v[i] += dt * a[i];
      }
    }
    S *rho = sys.rho(), *drho = sys.drho();
    for (std::size_t i = evo.first; i < evo.second; ++i) rho[i] += dt * drho[i];
    return dt;
  }
  void reorder(std::span<const std::uint32_t>) {}
  std::size_t storage_bytes() const { return 0; }
};

/// No storage_bytes() and no evaluations_per_step.
struct IntegratorWithoutStorage {
  template <class Sys>
  double step(Sys&) {
    return 0.0;
  }
  void reorder(std::span<const std::uint32_t>) {}
};

/// step() returns float for a double system.
struct IntegratorWrongStep {
  static constexpr int evaluations_per_step = 1;
  template <class Sys>
  float step(Sys&) {
    return 0.0f;
  }
  void reorder(std::span<const std::uint32_t>) {}
  std::size_t storage_bytes() const { return 0; }
};

static_assert(sph::IntegrableSystem<FreeParticleUser>,
              "a minimal user system must model IntegrableSystem");
static_assert(!sph::IntegrableSystem<SystemWithoutDrift>, "drift(d) is required");
static_assert(!sph::IntegrableSystem<SystemWrongTimeStep>, "time_step() must return scalar_type");
static_assert(sph::Integrator<EulerUser<double, 1>, FreeParticleUser>,
              "a minimal user integrator must model Integrator");
static_assert(!sph::Integrator<IntegratorWithoutStorage, FreeParticleUser>,
              "storage_bytes() and evaluations_per_step are required");
static_assert(!sph::Integrator<IntegratorWrongStep, FreeParticleUser>,
              "step() must return the system's scalar_type");
static_assert(!sph::Integrator<EulerUser<double, 1>, SystemWithoutDrift>,
              "no integrator for a non-IntegrableSystem");
static_assert(sph::Integrator<sph::PredictorCorrector<double, 1>, FreeParticleUser>,
              "PredictorCorrector advances a user system");
static_assert(sph::Integrator<sph::Verlet<double, 1>, FreeParticleUser>,
              "Verlet advances a user system");
static_assert(sph::Integrator<sph::Symplectic<double, 1>, FreeParticleUser>,
              "Symplectic advances a user system");

// ---- MigratableIntegrator: history that moves with its particle to another process ----

/// Euler keeps nothing between steps, and says so.
template <class S, int D>
struct EulerWithoutHistory : EulerUser<S, D> {
  static constexpr int history_values = 0;
};

/// A leapfrog-like integrator keeping one previous density per particle, and able to move it.
struct OneValueHistory : EulerUser<double, 1> {
  static constexpr int history_values = 1;
  std::vector<double> previous;
  std::size_t history_size() const { return previous.size(); }
  void history(std::size_t i, double* out) const { out[0] = previous[i]; }
  void resize_history(std::size_t n) { previous.resize(n); }
  void set_history(std::size_t i, const double* in) { previous[i] = in[0]; }
};

/// Declares a history but cannot hand it over (no history(i, out)).
struct HistoryThatCannotMove : EulerUser<double, 1> {
  static constexpr int history_values = 1;
  std::size_t history_size() const { return 0; }
  void resize_history(std::size_t) {}
  void set_history(std::size_t, const double*) {}
};

static_assert(sph::MigratableIntegrator<EulerWithoutHistory<double, 1>, double>,
              "an integrator without history migrates by saying history_values = 0");
static_assert(sph::MigratableIntegrator<OneValueHistory, double>,
              "a history with the four calls migrates");
static_assert(!sph::MigratableIntegrator<EulerUser<double, 1>, double>,
              "history_values is required: silence is not 'no history'");
static_assert(!sph::MigratableIntegrator<HistoryThatCannotMove, double>,
              "a declared history needs history(i, out)");
static_assert(sph::MigratableIntegrator<sph::Symplectic<double, 3>, double> &&
                  sph::MigratableIntegrator<sph::PredictorCorrector<float, 2>, float> &&
                  sph::MigratableIntegrator<sph::Verlet<float, 3>, float>,
              "the library's integrators migrate");

// ---- the solver composes them ----

using K2 = sph::WendlandC2<double, 2>;
using LibrarySolver =
    sph::Solver<double, 2, K2, sph::Tait<double>, sph::ArtificialViscosity<double>,
                sph::NoDensityTreatment, sph::Symplectic<double, 2>, sph::DynamicBoundary<double>,
                sph::Xsph<double>>;
using LibrarySolver3f = sph::Solver<float, 3, sph::WendlandC2<float, 3>, sph::Tait<float>,
                                    sph::LaminarSpsViscosity<float>, sph::MlsFilter,
                                    sph::Verlet<float, 3>, sph::DynamicBoundary<float>>;
using UserSolver = sph::Solver<double, 2, K2, sph::Tait<double>, InviscidUser, DiffusionUser,
                               EulerUser<double, 2>, FrozenBoundaryUser, QuarterXsphUser>;

static_assert(sph::IntegrableSystem<LibrarySolver>, "the solver is an IntegrableSystem");
static_assert(sph::IntegrableSystem<LibrarySolver3f>, "the float 3D solver is an IntegrableSystem");
static_assert(sph::IntegrableSystem<UserSolver>,
              "a solver of user components is an IntegrableSystem");
static_assert(sph::Integrator<sph::PredictorCorrector<double, 2>, LibrarySolver>,
              "PredictorCorrector advances the solver");
static_assert(sph::Integrator<sph::Verlet<float, 3>, LibrarySolver3f>,
              "Verlet advances the solver");
static_assert(sph::Integrator<sph::Symplectic<double, 2>, UserSolver>,
              "Symplectic advances a user-composed solver");
static_assert(sph::Integrator<EulerUser<double, 2>, LibrarySolver>,
              "a user integrator advances the solver");
static_assert(LibrarySolver::uses_xsph && !LibrarySolver::uses_sps &&
                  !LibrarySolver::uses_diffusion,
              "the solver's traits follow its components");
static_assert(LibrarySolver3f::uses_sps && !LibrarySolver3f::uses_xsph, "SPS and no XSPH");
static_assert(UserSolver::uses_diffusion && UserSolver::uses_xsph,
              "user diffusion and transport are seen");

// ---- what one solver needs of each family: KernelFor, ViscosityFor, DensityTreatmentFor,
// IntegratorFor; TransportTerm and DensityEvolvingBoundary ----

static_assert(sph::KernelFor<K2, double, 2>, "a 2D double kernel fits a 2D double solver");
static_assert(!sph::KernelFor<sph::WendlandC2<double, 3>, double, 2>,
              "a 3D kernel does not fit a 2D solver");
static_assert(!sph::KernelFor<sph::WendlandC2<float, 2>, double, 2>,
              "a float kernel does not fit a double solver");
static_assert(sph::ViscosityFor<sph::LaminarSpsViscosity<double>, 3> &&
                  sph::ViscosityFor<InviscidUser, 2>,
              "SPS and plain viscosities fit");
static_assert(!sph::ViscosityFor<ViscosityWithoutNu, 2>, "a non-Viscosity does not fit");
static_assert(sph::DensityTreatmentFor<EveryStepShepardUser, 2> &&
                  sph::DensityTreatmentFor<DiffusionUser, 3> &&
                  sph::DensityTreatmentFor<PlainDensityUser, 2>,
              "a filter, a diffusion term and no treatment fit");
static_assert(!sph::DensityTreatmentFor<ThreeDimensionalFilter, 2> &&
                  !sph::DensityTreatmentFor<DiffusionWrongPrecision, 2>,
              "a filter without 2D sums, or a diffusion of the wrong precision, does not fit");
static_assert(sph::IntegratorFor<EulerUser<double, 2>, double, 2> &&
                  sph::IntegratorFor<sph::Verlet<float, 3>, float, 3>,
              "user and library integrators fit");
static_assert(!sph::IntegratorFor<IntegratorWrongStep, double, 2> &&
                  !sph::IntegratorFor<IntegratorWithoutStorage, double, 2>,
              "an integrator that misses the contract does not fit");
static_assert(sph::TransportTerm<QuarterXsphUser> && !sph::TransportTerm<TransportWithoutDrift> &&
                  !sph::TransportTerm<sph::NoXsph>,
              "TransportTerm asks for scalar_type, pair_weight and drift");
static_assert(sph::DensityEvolvingBoundary<HalfRateBoundaryUser> &&
                  !sph::DensityEvolvingBoundary<EvolvingBoundaryWithoutRate>,
              "DensityEvolvingBoundary asks for density_rate");

/// Whether Solver<double, 2, ...> accepts these components (its constraints hold).
template <class Visc, class Dens, class Bound, class Transport>
concept SolverAccepts = requires {
  typename sph::Solver<double, 2, K2, sph::Tait<double>, Visc, Dens, sph::Symplectic<double, 2>,
                       Bound, Transport>;
};

static_assert(SolverAccepts<InviscidUser, PlainDensityUser, FrozenBoundaryUser, sph::NoXsph>,
              "user components are accepted");
static_assert(!SolverAccepts<ViscosityWithoutNu, PlainDensityUser, FrozenBoundaryUser, sph::NoXsph>,
              "a non-Viscosity is rejected");
static_assert(!SolverAccepts<InviscidUser, DensityWithoutName, FrozenBoundaryUser, sph::NoXsph>,
              "a non-DensityTreatment is rejected");
static_assert(!SolverAccepts<InviscidUser, PlainDensityUser, BoundaryWithoutTrait, sph::NoXsph>,
              "a non-BoundaryTreatment is rejected");
static_assert(
    !SolverAccepts<InviscidUser, PlainDensityUser, FrozenBoundaryUser, TransportWithoutDrift>,
    "a non-TransportCorrection is rejected");
static_assert(
    SolverAccepts<InviscidUser, EveryStepShepardUser, HalfRateBoundaryUser, QuarterXsphUser>,
    "a user filter, boundary and transport are accepted");
static_assert(!SolverAccepts<InviscidUser, ThreeDimensionalFilter, FrozenBoundaryUser, sph::NoXsph>,
              "a 3D-only filter is rejected by a 2D solver");
static_assert(!SolverAccepts<InviscidUser, FilterWithoutDensity, FrozenBoundaryUser, sph::NoXsph>,
              "a filter without density(sums, rho) is rejected");
static_assert(
    !SolverAccepts<InviscidUser, PlainDensityUser, EvolvingBoundaryWithoutRate, sph::NoXsph>,
    "a density-evolving boundary without density_rate() is rejected");

/// Whether Solver<double, 2, ...> accepts this integrator.
template <class Integrator>
concept SolverAcceptsIntegrator = requires {
  typename sph::Solver<double, 2, K2, sph::Tait<double>, InviscidUser, PlainDensityUser, Integrator,
                       FrozenBoundaryUser>;
};

static_assert(SolverAcceptsIntegrator<EulerUser<double, 2>>, "a user integrator is accepted");
static_assert(!SolverAcceptsIntegrator<IntegratorWithoutStorage>,
              "an integrator without storage_bytes() is rejected at the declaration");
static_assert(!SolverAcceptsIntegrator<IntegratorWrongStep>,
              "an integrator whose step() returns another scalar is rejected");

/// The scene both running tests use: a 2D block of water 0.2 m x 0.1 m in a tank with two wall
/// layers, dx = 2 cm, h = 1.3 dx, c0 = 20 m/s, under gravity.
struct BlockScene {
  static constexpr double dx = 0.02, h = 1.3 * dx, c0 = 20;
  sph::InitialParticles<double, 2> init;
  sph::SolverParameters<double, 2> par;
  BlockScene() {
    init.fluid = sph::fill_box(sph::Box<double, 2>{{0, 0}, {0.2, 0.1}}, dx);
    init.boundary = sph::tank_walls(sph::Box<double, 2>{{0, 0}, {0.2, 0.3}}, dx, 2, true);
    par.dx = dx;
    par.h = h;
    par.c0 = c0;
    par.gravity = {0, -9.81};
    par.domain.lo = {-0.1, -0.1};
    par.domain.hi = {0.3, 0.4};
  }
};

}  // namespace

TEST_CASE("concepts: a solver composed only of user components runs") {
  // The static_asserts above are the test; this runs the user composition a few steps: a
  // still 2D block on a frozen floor under gravity, advanced by the user's Euler integrator.
  using S = double;
  const S h = BlockScene::h, c0 = BlockScene::c0;
  BlockScene scene;
  auto& init = scene.init;
  auto& par = scene.par;
  UserSolver solver({K2(h), sph::Tait<S>(1000, c0), InviscidUser{}, DiffusionUser{},
                     EulerUser<S, 2>{}, FrozenBoundaryUser{}, QuarterXsphUser{}},
                    par, init);
  for (int k = 0; k < 3; ++k) REQUIRE(!solver.step());
  CHECK(solver.counters().steps == 3);
  CHECK(solver.counters().evaluations == 3 * EulerUser<S, 2>::evaluations_per_step);
  CHECK(solver.time() > 0);
  // frozen boundary: its density never changes
  bool frozen = solver.boundary_count() > 0;
  for (std::size_t i = 0; i < solver.boundary_count(); ++i)
    frozen = frozen && solver.density(i) == 1000.0;
  CHECK(frozen);
  // and the user Euler step on the free particle
  FreeParticleUser p;
  EulerUser<double, 1> euler;
  CHECK(euler.step(p) == 0.1);
  CHECK(p.x_ == doctest::Approx(0.1));
}

TEST_CASE("concepts: a user filter, boundary and transport plug in without solver changes") {
  // The user's Shepard filter follows the contract the library's ShepardFilter does, so two
  // solvers that differ only in which of the two they use must agree to the last bit; the
  // user's boundary and transport terms run in the same loops.
  using S = double;
  const S h = BlockScene::h, c0 = BlockScene::c0;
  BlockScene scene;
  auto& init = scene.init;
  auto& par = scene.par;
  init.fluid_velocity.assign(init.fluid.size(), sph::Vec<S, 2>{0.3, -0.2});
  par.monitor.min_distance_fraction = 0;
  using Visc = sph::ArtificialViscosity<S>;
  using Integ = sph::Symplectic<S, 2>;
  sph::Solver<S, 2, K2, sph::Tait<S>, Visc, EveryStepShepardUser, Integ, HalfRateBoundaryUser,
              QuarterXsphUser>
      user({K2(h), sph::Tait<S>(1000, c0), Visc({.alpha = 0.1, .h = h, .c0 = c0}),
            EveryStepShepardUser{}, Integ{}, HalfRateBoundaryUser{}, QuarterXsphUser{}},
           par, init);
  sph::Solver<S, 2, K2, sph::Tait<S>, Visc, sph::ShepardFilter, Integ, HalfRateBoundaryUser,
              QuarterXsphUser>
      library({K2(h), sph::Tait<S>(1000, c0), Visc({.alpha = 0.1, .h = h, .c0 = c0}),
               sph::ShepardFilter(1), Integ{}, HalfRateBoundaryUser{}, QuarterXsphUser{}},
              par, init);
  for (int k = 0; k < 5; ++k) {
    REQUIRE(!user.step());
    REQUIRE(!library.step());
  }
  CHECK(user.counters().filter_applications == 5);
  bool same = user.size() == library.size();
  bool walls_moved = false;
  for (std::size_t i = 0; same && i < user.size(); ++i) {
    same = user.density(i) == library.density(i) && user.position(i) == library.position(i);
    if (!user.is_fluid(i)) walls_moved = walls_moved || user.density(i) != 1000.0;
  }
  CHECK(same);
  // the user's boundary rate is summed: walls under moving water change density
  CHECK(walls_moved);
}

TEST_CASE("concepts: a user shifting law plugs in without solver changes") {
  // The same still block with and without the user's law: the shifting pass runs it, moving
  // the fluid particles whose support is full by exactly 0.001 h per step, and no others.
  using S = double;
  const S h = BlockScene::h, c0 = BlockScene::c0;
  BlockScene scene;
  using Visc = sph::ArtificialViscosity<S>;
  using Integ = sph::Symplectic<S, 2>;
  using Bound = sph::DynamicBoundary<S>;
  sph::Solver<S, 2, K2, sph::Tait<S>, Visc, sph::NoDensityTreatment, Integ, Bound, sph::NoXsph,
              FixedShiftUser>
      shifted({K2(h),
               sph::Tait<S>(1000, c0),
               Visc({.alpha = 0.1, .h = h, .c0 = c0}),
               {},
               Integ{},
               Bound(1000),
               {},
               FixedShiftUser(h)},
              scene.par, scene.init);
  sph::Solver<S, 2, K2, sph::Tait<S>, Visc, sph::NoDensityTreatment, Integ, Bound> plain(
      {K2(h),
       sph::Tait<S>(1000, c0),
       Visc({.alpha = 0.1, .h = h, .c0 = c0}),
       {},
       Integ{},
       Bound(1000)},
      scene.par, scene.init);
  REQUIRE(!shifted.step());
  REQUIRE(!plain.step());
  // Both sort the same way at the start of the step and do not sort again (a shift of 0.001 h
  // is far below skin/2), so index i is the same particle in both.
  CHECK(shifted.counters().skin_sorts == 0);
  int moved = 0;
  double largest = 0;
  for (std::size_t i = 0; i < shifted.size(); ++i) {
    REQUIRE(shifted.id(i) == plain.id(i));
    const double d = (shifted.position(i) - plain.position(i)).norm();
    largest = std::max(largest, d);
    if (d > 1e-6 * h) ++moved;
  }
  CHECK(moved > 0);
  CHECK(largest == doctest::Approx(0.001 * h).epsilon(1e-6));
}

TEST_CASE("concepts: a user interpolating boundary plugs in without solver changes") {
  // The user's Shepard ghost boundary under a block whose density grows with height: after a
  // rate evaluation every wall particle holds the Shepard density of its ghost node, summed here
  // over every fluid particle; the ghost offsets follow the solver's sort of the walls.
  using S = double;
  const S h = BlockScene::h, c0 = BlockScene::c0;
  BlockScene scene;
  auto& init = scene.init;
  for (const auto& p : init.fluid) init.fluid_density.push_back(1000 * (1 + 0.02 * p[1] / 0.1));
  const sph::Box<S, 2> inside{{0, 0}, {0.2, 0.3}};
  init.boundary_ghost_offset = sph::ghost_offsets_inside(inside, init.boundary);
  using Visc = sph::ArtificialViscosity<S>;
  using Integ = sph::Symplectic<S, 2>;
  using Sol = sph::Solver<S, 2, K2, sph::Tait<S>, Visc, sph::NoDensityTreatment, Integ,
                          ShepardGhostBoundaryUser>;
  Sol solver({K2(h),
              sph::Tait<S>(1000, c0),
              Visc({.alpha = 0.1, .h = h, .c0 = c0}),
              {},
              Integ{},
              ShepardGhostBoundaryUser{}},
             scene.par, init);
  solver.evaluate_rates();
  const K2 kernel(h);
  const S m = solver.particle_mass();
  int wet = 0;
  for (std::size_t i = 0; i < solver.boundary_count(); ++i) {
    const auto g = init.boundary[solver.id(i)] + init.boundary_ghost_offset[solver.id(i)];
    S mw = 0, vw = 0;
    for (std::size_t k = 0; k < init.fluid.size(); ++k) {
      const S w = sph::value(kernel, sph::Vec<S, 2>(g - init.fluid[k]));
      mw += m * w;
      vw += m / init.fluid_density[k] * w;
    }
    const S expected = vw > 0 ? mw / vw : 1000.0;
    if (vw > 0) ++wet;
    CHECK(solver.density(i) == doctest::Approx(expected).epsilon(1e-12));
  }
  CHECK(wet > 0);
  for (int k = 0; k < 3; ++k) REQUIRE(!solver.step());
  // and without the ghost offsets the solver refuses the composition by name
  init.boundary_ghost_offset.clear();
  CHECK_THROWS_WITH_AS(Sol({K2(h),
                            sph::Tait<S>(1000, c0),
                            Visc({.alpha = 0.1, .h = h, .c0 = c0}),
                            {},
                            Integ{},
                            ShepardGhostBoundaryUser{}},
                           scene.par, init),
                       doctest::Contains("boundary_ghost_offset"), sph::invalid_argument);
}
