/// Compile-time tests of the sph::Kernel and sph::EquationOfState concepts.
#include <doctest/doctest.h>

#include <numbers>

#include "sph/core/types.hpp"
#include "sph/eos/concepts.hpp"
#include "sph/eos/linear.hpp"
#include "sph/eos/tait.hpp"
#include "sph/kernel/concepts.hpp"
#include "sph/kernel/cubic_spline.hpp"
#include "sph/kernel/wendland_c2.hpp"
#include "sph/kernel/wendland_c4.hpp"
#include "sph/scene/hydrostatic.hpp"

namespace {

/// A user kernel: Lucy (1977) quartic in 3D, W = 105 / (16 pi h^3) (1 + 3q)(1 - q)^3, q = r/h <= 1.
struct UserLucyKernel {
  using scalar_type = double;
  static constexpr int dimension = 3;
  double smoothing_length = 1;

  double h() const { return smoothing_length; }
  double support_radius() const { return smoothing_length; }
  double w(double r) const {
    const double q = r / smoothing_length;
    const double t = q < 1 ? 1 - q : 0;
    return normalisation() * (1 + 3 * q) * t * t * t;
  }
  double grad_factor(double r) const {
    const double q = r / smoothing_length;
    const double t = q < 1 ? 1 - q : 0;
    return -12 * normalisation() * t * t / (smoothing_length * smoothing_length);
  }
  double normalisation() const {
    return 105 / (16 * std::numbers::pi * smoothing_length * smoothing_length * smoothing_length);
  }
};

/// Like UserLucyKernel but without grad_factor.
struct KernelWithoutGradFactor {
  using scalar_type = double;
  static constexpr int dimension = 3;
  double h() const { return 1; }
  double support_radius() const { return 1; }
  double w(double) const { return 0; }
};

/// A kernel whose w returns float although scalar_type is double.
struct KernelWithWrongReturnType {
  using scalar_type = double;
  static constexpr int dimension = 3;
  double h() const { return 1; }
  double support_radius() const { return 1; }
  float w(double) const { return 0; }
  double grad_factor(double) const { return 0; }
};

/// A kernel in four dimensions.
struct KernelInFourDimensions {
  using scalar_type = double;
  static constexpr int dimension = 4;
  double h() const { return 1; }
  double support_radius() const { return 1; }
  double w(double) const { return 0; }
  double grad_factor(double) const { return 0; }
};

/// A kernel whose dimension is a run-time value.
struct KernelWithRuntimeDimension {
  using scalar_type = double;
  int dimension = 3;
  double h() const { return 1; }
  double support_radius() const { return 1; }
  double w(double) const { return 0; }
  double grad_factor(double) const { return 0; }
};

/// A kernel with an integer scalar type.
struct KernelWithIntegerScalar {
  using scalar_type = int;
  static constexpr int dimension = 3;
  int h() const { return 1; }
  int support_radius() const { return 1; }
  int w(int) const { return 0; }
  int grad_factor(int) const { return 0; }
};

/// A user equation of state: isothermal, p = c^2 rho.
struct UserIsothermalGas {
  using scalar_type = float;
  float c = 1;
  float pressure(float rho) const { return c * c * rho; }
  float sound_speed(float) const { return c; }
  float rest_density() const { return 0; }
};

/// UserIsothermalGas solved for the density: rho = p / c^2.
struct UserInvertibleIsothermalGas : UserIsothermalGas {
  float density(float p) const { return p / (c * c); }
};

/// True when sph::hydrostatic_density accepts E (it is constrained on InvertibleEquationOfState).
template <class E>
concept StartsAtHydrostaticDensity = requires(const E& e) {
  sph::hydrostatic_density(e, 9.81f, 1.0f, 0.5f);
};

/// Like UserIsothermalGas but without sound_speed.
struct EosWithoutSoundSpeed {
  using scalar_type = float;
  float pressure(float rho) const { return rho; }
  float rest_density() const { return 0; }
};

/// Like UserIsothermalGas but without scalar_type.
struct EosWithoutScalarType {
  float pressure(float rho) const { return rho; }
  float sound_speed(float) const { return 1; }
  float rest_density() const { return 0; }
};

/// True when sph::value and sph::gradient accept K (they are constrained on sph::Kernel).
template <class K>
concept EvaluableFromDistanceVector = requires(const K& k, const sph::Vec<double, 3>& rij) {
  sph::value(k, rij);
  sph::gradient(k, rij);
};

template <template <class, int> class K>
constexpr bool all_instantiations_are_kernels =
    sph::Kernel<K<float, 1>>&& sph::Kernel<K<float, 2>>&& sph::Kernel<K<float, 3>>&&
        sph::Kernel<K<double, 1>>&& sph::Kernel<K<double, 2>>&& sph::Kernel<K<double, 3>>;

}  // namespace

static_assert(sph::Kernel<UserLucyKernel>, "a user type with the five members is a Kernel");
static_assert(EvaluableFromDistanceVector<UserLucyKernel>,
              "sph::value and sph::gradient accept a user Kernel");
static_assert(!sph::Kernel<KernelWithoutGradFactor>, "grad_factor is required");
static_assert(!EvaluableFromDistanceVector<KernelWithoutGradFactor>,
              "sph::value and sph::gradient reject a type that is not a Kernel");
static_assert(!sph::Kernel<KernelWithWrongReturnType>, "w must return scalar_type exactly");
static_assert(!sph::Kernel<KernelInFourDimensions>, "dimension must be 1, 2 or 3");
static_assert(!sph::Kernel<KernelWithRuntimeDimension>, "dimension must be a constant");
static_assert(!sph::Kernel<KernelWithIntegerScalar>, "scalar_type must be floating point");
static_assert(!sph::Kernel<double>, "a scalar is not a Kernel");

static_assert(all_instantiations_are_kernels<sph::CubicSpline>,
              "CubicSpline<float|double, 1|2|3> model sph::Kernel");
static_assert(all_instantiations_are_kernels<sph::WendlandC2>,
              "WendlandC2<float|double, 1|2|3> model sph::Kernel");
static_assert(all_instantiations_are_kernels<sph::WendlandC4>,
              "WendlandC4<float|double, 1|2|3> model sph::Kernel");
static_assert(sph::CubicSpline<double, 3>::kappa == 2, "cubic spline support is 2h");
static_assert(sph::WendlandC2<float, 2>::dimension == 2, "dimension is the template argument");

static_assert(sph::EquationOfState<UserIsothermalGas>,
              "a user type with the three members is an EquationOfState");
static_assert(!sph::EquationOfState<EosWithoutSoundSpeed>, "sound_speed is required");
static_assert(!sph::EquationOfState<EosWithoutScalarType>, "scalar_type is required");
static_assert(!sph::EquationOfState<UserLucyKernel>, "a Kernel is not an EquationOfState");
static_assert(sph::EquationOfState<sph::Tait<float>> && sph::EquationOfState<sph::Tait<double>>,
              "Tait<float|double> model sph::EquationOfState");
static_assert(sph::EquationOfState<sph::Linear<float>> && sph::EquationOfState<sph::Linear<double>>,
              "Linear<float|double> model sph::EquationOfState");
static_assert(sph::InvertibleEquationOfState<UserInvertibleIsothermalGas>,
              "a user EquationOfState with density(p) is an InvertibleEquationOfState");
static_assert(!sph::InvertibleEquationOfState<UserIsothermalGas>, "density(p) is required");
static_assert(StartsAtHydrostaticDensity<UserInvertibleIsothermalGas>,
              "hydrostatic_density accepts a user InvertibleEquationOfState");
static_assert(!StartsAtHydrostaticDensity<UserIsothermalGas>,
              "hydrostatic_density rejects an equation of state without density(p)");
static_assert(sph::InvertibleEquationOfState<sph::Tait<float>> &&
                  sph::InvertibleEquationOfState<sph::Linear<double>>,
              "Tait and Linear model sph::InvertibleEquationOfState");

TEST_CASE("kernel and eos concepts hold at compile time") {
  const UserLucyKernel kernel{};
  CHECK(sph::value(kernel, sph::Vec<double, 3>::Zero()) == kernel.w(0));
}
