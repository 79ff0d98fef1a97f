/// Tests of the equations of state: rest state, compressibility, sound speed, inverse and
/// argument validation.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "sph/core/error.hpp"
#include "sph/eos/linear.hpp"
#include "sph/eos/tait.hpp"

namespace {

/// Central difference dp/drho at rho in precision S, divided by the representable step.
template <class E>
double pressure_slope(const E& eos, double rho, double relative_step) {
  using S = typename E::scalar_type;
  const S rho_plus = static_cast<S>(rho * (1.0 + relative_step));
  const S rho_minus = static_cast<S>(rho * (1.0 - relative_step));
  return (static_cast<double>(eos.pressure(rho_plus)) -
          static_cast<double>(eos.pressure(rho_minus))) /
         (static_cast<double>(rho_plus) - static_cast<double>(rho_minus));
}

/// Step and relative tolerance of the central differences: truncation is
/// (gamma-1)(gamma-2)/6 step^2 (5e-10 in double, 5e-6 in float for gamma = 7) and round-off
/// about eps / (gamma step) (1e-12 in double, 1e-5 in float).
template <class S>
constexpr double slope_step = std::is_same_v<S, double> ? 1e-5 : 1e-3;
template <class S>
constexpr double slope_tolerance = std::is_same_v<S, double> ? 1e-8 : 1e-4;

/// Densities checked away from the rest state: 0.95 rho0 to 1.05 rho0.
constexpr std::array<double, 6> density_ratios{0.95, 0.97, 0.99, 1.01, 1.03, 1.05};

/// Checks p(rho0) = 0, dp/drho(rho0) = c0^2, c^2 = dp/drho near rho0 and density(p(rho)) = rho.
template <class E>
void check_barotropic_consistency(const E& eos, double c0) {
  using S = typename E::scalar_type;
  const double rho0 = static_cast<double>(eos.rest_density());

  CHECK(eos.pressure(eos.rest_density()) == S(0));
  CHECK(eos.sound_speed(eos.rest_density()) == static_cast<S>(c0));
  CHECK(eos.density(S(0)) == eos.rest_density());

  const double slope_at_rest = pressure_slope(eos, rho0, slope_step<S>);
  INFO("dp/drho(rho0) / c0^2 - 1 = " << slope_at_rest / (c0 * c0) - 1.0);
  CHECK(std::fabs(slope_at_rest / (c0 * c0) - 1.0) < slope_tolerance<S>);

  double worst_slope = 0;
  double worst_round_trip = 0;
  for (const double ratio : density_ratios) {
    const double rho = ratio * rho0;
    const double c = static_cast<double>(eos.sound_speed(static_cast<S>(rho)));
    worst_slope =
        std::max(worst_slope, std::fabs(pressure_slope(eos, rho, slope_step<S>) / (c * c) - 1.0));
    const S rho_s = static_cast<S>(rho);
    const double round_trip = static_cast<double>(eos.density(eos.pressure(rho_s)));
    worst_round_trip =
        std::max(worst_round_trip, std::fabs(round_trip / static_cast<double>(rho_s) - 1.0));
  }
  INFO("worst |dp/drho / c^2 - 1| = " << worst_slope);
  CHECK(worst_slope < slope_tolerance<S>);
  // density(pressure(rho)) is well conditioned: a few ulp of rho.
  const double round_trip_tolerance = 16 * static_cast<double>(std::numeric_limits<S>::epsilon());
  INFO("worst |density(pressure(rho)) / rho - 1| = " << worst_round_trip);
  CHECK(worst_round_trip < round_trip_tolerance);
}

template <class S>
const std::array<S, 4> invalid_positive_values{S(0), S(-1), std::numeric_limits<S>::quiet_NaN(),
                                               std::numeric_limits<S>::infinity()};

}  // namespace

TEST_CASE_TEMPLATE("eos Tait is consistent with its sound speed and inverse", S, float, double) {
  SUBCASE("water, gamma = 7 (multiplication path)") {
    const sph::Tait<S> eos(S(1000), S(20));
    CHECK(eos.gamma() == S(7));
    CHECK(eos.reference_sound_speed() == S(20));
    CHECK(eos.b() == S(20) * S(20) * S(1000) / S(7));
    check_barotropic_consistency(eos, 20.0);
  }
  SUBCASE("gamma = 3.5 (std::pow path)") {
    const sph::Tait<S> eos(S(998.2), S(35), S(3.5));
    check_barotropic_consistency(eos, 35.0);
  }
  SUBCASE("gamma = 1 is accepted and makes the law linear") {
    const sph::Tait<S> eos(S(1.2), S(10), S(1));
    check_barotropic_consistency(eos, 10.0);
    CHECK(eos.sound_speed(S(1.3)) == doctest::Approx(10.0));
  }
  SUBCASE("the gamma = 7 multiplication path agrees with std::pow") {
    const sph::Tait<S> eos(S(1000), S(20));
    for (const double ratio : density_ratios) {
      const double x = static_cast<double>(static_cast<S>(ratio * 1000.0)) / 1000.0;
      const double expected = static_cast<double>(eos.b()) * (std::pow(x, 7.0) - 1.0);
      const double p = static_cast<double>(eos.pressure(static_cast<S>(ratio * 1000.0)));
      INFO("rho / rho0 = " << ratio);
      CHECK(std::fabs(p - expected) <
            64 * static_cast<double>(std::numeric_limits<S>::epsilon()) * eos.b());
    }
  }
}

TEST_CASE_TEMPLATE("eos Linear is consistent with its sound speed and inverse", S, float, double) {
  const sph::Linear<S> eos(S(1000), S(20));
  CHECK(eos.reference_sound_speed() == S(20));
  CHECK(eos.sound_speed(S(1040)) == S(20));
  CHECK(eos.pressure(S(1010)) == doctest::Approx(400.0 * 10.0));
  check_barotropic_consistency(eos, 20.0);
}

TEST_CASE_TEMPLATE("eos constructors and inverses reject invalid arguments", S, float, double) {
  for (const S bad : invalid_positive_values<S>) {
    INFO("value = " << bad);
    CHECK_THROWS_WITH_AS(sph::Tait<S>(bad, S(20)), doctest::Contains("sph: rho0 = "),
                         sph::invalid_argument);
    CHECK_THROWS_WITH_AS(sph::Tait<S>(S(1000), bad), doctest::Contains("sph: c0 = "),
                         sph::invalid_argument);
    CHECK_THROWS_WITH_AS(sph::Linear<S>(bad, S(20)), doctest::Contains("sph: rho0 = "),
                         sph::invalid_argument);
    CHECK_THROWS_WITH_AS(sph::Linear<S>(S(1000), bad), doctest::Contains("sph: c0 = "),
                         sph::invalid_argument);
  }
  const std::array<S, 4> bad_gammas{S(0.99), S(-7), std::numeric_limits<S>::quiet_NaN(),
                                    std::numeric_limits<S>::infinity()};
  for (const S gamma : bad_gammas) {
    INFO("gamma = " << gamma);
    CHECK_THROWS_WITH_AS(sph::Tait<S>(S(1000), S(20), gamma), doctest::Contains("sph: gamma = "),
                         sph::invalid_argument);
  }

  // The inverse exists only for p > -B (Tait) and p > -c0^2 rho0 (Linear).
  const sph::Tait<S> tait(S(1000), S(20));
  CHECK_THROWS_WITH_AS(static_cast<void>(tait.density(-tait.b())), doctest::Contains("sph: p = "),
                       sph::invalid_argument);
  CHECK_THROWS_WITH_AS(static_cast<void>(tait.density(std::numeric_limits<S>::quiet_NaN())),
                       doctest::Contains("sph: p = "), sph::invalid_argument);
  CHECK(tait.density(S(-0.5) * tait.b()) > S(0));
  const sph::Linear<S> linear(S(1000), S(20));
  CHECK_THROWS_WITH_AS(static_cast<void>(linear.density(S(-400) * S(1000))),
                       doctest::Contains("sph: p = "), sph::invalid_argument);
  CHECK(linear.density(S(-200) * S(1000)) == doctest::Approx(500.0));
}
