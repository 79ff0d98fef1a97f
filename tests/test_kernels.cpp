/// Tests of the smoothing kernels: normalisation, gradient consistency, support, second moments,
/// argument validation and partition of unity on regular lattices.
#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <tuple>
#include <type_traits>
#include <vector>

#include "sph/core/error.hpp"
#include "sph/kernel/concepts.hpp"
#include "sph/kernel/cubic_spline.hpp"
#include "sph/kernel/wendland_c2.hpp"
#include "sph/kernel/wendland_c4.hpp"

namespace {

using AllKernels = std::tuple<
    sph::CubicSpline<float, 1>, sph::CubicSpline<float, 2>, sph::CubicSpline<float, 3>,
    sph::CubicSpline<double, 1>, sph::CubicSpline<double, 2>, sph::CubicSpline<double, 3>,
    sph::WendlandC2<float, 1>, sph::WendlandC2<float, 2>, sph::WendlandC2<float, 3>,
    sph::WendlandC2<double, 1>, sph::WendlandC2<double, 2>, sph::WendlandC2<double, 3>,
    sph::WendlandC4<float, 1>, sph::WendlandC4<float, 2>, sph::WendlandC4<float, 3>,
    sph::WendlandC4<double, 1>, sph::WendlandC4<double, 2>, sph::WendlandC4<double, 3>>;

/// Smoothing lengths every property is checked at (tests the h scaling of the normalisation).
constexpr std::array<double, 2> smoothing_lengths{0.37, 2.9};

/// Relative tolerance of quadrature identities (normalisation, moments): the kernels are
/// polynomial on [0, h] and [h, 2h], so Gauss-Legendre is exact and only round-off in S remains.
template <class S>
constexpr double quadrature_tolerance = std::is_same_v<S, double> ? 1e-6 : 1e-5;

/// Nodes and weights of n-point Gauss-Legendre quadrature on [-1, 1].
struct GaussLegendre {
  std::vector<double> nodes;
  std::vector<double> weights;
};

/// Newton iteration on the Legendre recurrence, in long double.
GaussLegendre gauss_legendre(int n) {
  GaussLegendre rule{std::vector<double>(static_cast<std::size_t>(n)),
                     std::vector<double>(static_cast<std::size_t>(n))};
  const long double pi = std::numbers::pi_v<long double>;
  for (int i = 0; i < n; ++i) {
    long double x = std::cos(pi * (i + 0.75L) / (n + 0.5L));
    long double derivative = 0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      long double p_prev = 1;
      long double p = x;
      for (int k = 2; k <= n; ++k) {
        const long double p_next = ((2 * k - 1) * x * p - (k - 1) * p_prev) / k;
        p_prev = p;
        p = p_next;
      }
      derivative = n * (x * p - p_prev) / (x * x - 1);
      const long double step = p / derivative;
      x -= step;
      if (std::fabs(step) < 1e-19L) {
        break;
      }
    }
    rule.nodes[static_cast<std::size_t>(i)] = static_cast<double>(x);
    rule.weights[static_cast<std::size_t>(i)] =
        static_cast<double>(2 / ((1 - x * x) * derivative * derivative));
  }
  return rule;
}

/// Integral of f over [a, b] with the rule mapped onto the interval.
template <class F>
double integrate(F f, double a, double b, const GaussLegendre& rule) {
  const double half = 0.5 * (b - a);
  const double mid = 0.5 * (a + b);
  double sum = 0;
  for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
    sum += rule.weights[i] * f(mid + half * rule.nodes[i]);
  }
  return half * sum;
}

/// Surface area of the unit sphere in D dimensions: 2, 2 pi, 4 pi.
constexpr double unit_sphere_area(int dimension) {
  return dimension == 1 ? 2.0 : dimension == 2 ? 2.0 * std::numbers::pi : 4.0 * std::numbers::pi;
}

/// Integral over R^D of a radial function f(r), as area_D * int_0^{2h} f(r) r^(D-1) dr, split at
/// r = h where the cubic spline changes polynomial piece.
template <class K, class F>
double radial_integral(const K& kernel, F f) {
  constexpr int D = K::dimension;
  const auto integrand = [&](double r) { return f(r) * std::pow(r, D - 1); };
  const double h = static_cast<double>(kernel.h());
  // 24 points: exact for polynomials of degree <= 47 on each piece.
  const GaussLegendre rule = gauss_legendre(24);
  return unit_sphere_area(D) *
         (integrate(integrand, 0.0, h, rule) + integrate(integrand, h, 2.0 * h, rule));
}

template <class K>
double w_at(const K& kernel, double r) {
  using S = typename K::scalar_type;
  return static_cast<double>(kernel.w(static_cast<S>(r)));
}

template <class K>
double grad_factor_at(const K& kernel, double r) {
  using S = typename K::scalar_type;
  return static_cast<double>(kernel.grad_factor(static_cast<S>(r)));
}

/// Analytic second moments int W r^2 dV / h^2 for D = 1, 2, 3, derived by hand. With
/// I_m = int_0^2 f(q) q^m dq for the unnormalised profile f, the moment is I_{D+1} / I_{D-1}, and
/// each I_m reduces to Beta integrals B(a, b) = (a-1)! (b-1)! / (a+b-1)! after q = 2 s.
template <class K>
struct SecondMoment;

/// Cubic spline, f = 1/4 (2-q)_+^3 - (1-q)_+^3: I_m = 6 m! (2^(m+2) - 1) / (m+4)!, so
/// I_0 = 3/4, I_1 = 7/20, I_2 = 1/4, I_3 = 31/140, I_4 = 9/40: moments 1/3, 31/49, 9/10.
template <class S, int D>
struct SecondMoment<sph::CubicSpline<S, D>> {
  static constexpr std::array<double, 3> over_h2{1.0 / 3.0, 31.0 / 49.0, 9.0 / 10.0};
};

/// Wendland C2. D = 1: I_m = 2^(m+1) [3 B(m+2, 4) + B(m+1, 4)], I_0 = 4/5, I_2 = 32/105.
/// D = 2, 3: I_m = 2^(m+1) [4 B(m+2, 5) + B(m+1, 5)], I_1 = 2/7, I_3 = 10/63, I_2 = 4/21,
/// I_4 = 16/105. Moments 8/21, 5/9, 4/5.
template <class S, int D>
struct SecondMoment<sph::WendlandC2<S, D>> {
  static constexpr std::array<double, 3> over_h2{8.0 / 21.0, 5.0 / 9.0, 4.0 / 5.0};
};

/// Wendland C4. D = 1: I_m = 2^(m+1) [8 B(m+3, 6) + 5 B(m+2, 6) + B(m+1, 6)], I_0 = 2/3,
/// I_2 = 8/45. D = 2, 3: I_m = 2^(m+1) [35/3 B(m+3, 7) + 6 B(m+2, 7) + B(m+1, 7)], I_1 = 2/9,
/// I_3 = 28/297, I_2 = 64/495, I_4 = 512/6435. Moments 4/15, 14/33, 8/13.
template <class S, int D>
struct SecondMoment<sph::WendlandC4<S, D>> {
  static constexpr std::array<double, 3> over_h2{4.0 / 15.0, 14.0 / 33.0, 8.0 / 13.0};
};

/// Sum over the points of the unit lattice Z^D of W(|x_i|) dx^D with dx = 1.
template <class K>
double lattice_sum(const K& kernel) {
  constexpr int D = K::dimension;
  const int extent = static_cast<int>(std::ceil(static_cast<double>(kernel.support_radius())));
  const int z_extent = D == 3 ? extent : 0;
  double sum = 0;
  for (int i = -extent; i <= extent; ++i) {
    for (int j = -extent; j <= extent; ++j) {
      for (int k = -z_extent; k <= z_extent; ++k) {
        sum += static_cast<double>(kernel.w(static_cast<typename K::scalar_type>(
            std::sqrt(static_cast<double>(i * i + j * j + k * k)))));
      }
    }
  }
  return sum;
}

}  // namespace

TEST_CASE_TEMPLATE_DEFINE("kernel integrates to one over its support", K, kernel_normalisation) {
  using S = typename K::scalar_type;
  for (const double h : smoothing_lengths) {
    const K kernel(static_cast<S>(h));
    const double integral = radial_integral(kernel, [&](double r) { return w_at(kernel, r); });
    INFO("h = " << h << ", integral - 1 = " << integral - 1.0);
    CHECK(std::fabs(integral - 1.0) < quadrature_tolerance<S>);
  }
}
TEST_CASE_TEMPLATE_APPLY(kernel_normalisation, AllKernels);

TEST_CASE_TEMPLATE_DEFINE("kernel gradient integrates to zero and its first moment is -I", K,
                          kernel_gradient_integral) {
  using S = typename K::scalar_type;
  constexpr int D = K::dimension;
  for (const double h : smoothing_lengths) {
    const K kernel(static_cast<S>(h));
    const double support = 2.0 * h;

    // int grad W dV = 0: tensor-product Gauss-Legendre over the cube [-2h, 2h]^D, summing the
    // vector sph::gradient; the rule is symmetric, so the sum must cancel to round-off.
    const int per_axis = D == 3 ? 32 : 64;
    const GaussLegendre rule = gauss_legendre(per_axis);
    std::array<double, D> total{};
    double total_magnitude = 0;
    const long points = std::lround(std::pow(per_axis, D));
    for (long point = 0; point < points; ++point) {
      long rest = point;
      sph::Vec<S, D> x;
      double weight = std::pow(support, D);
      for (int d = 0; d < D; ++d) {
        const auto n = static_cast<std::size_t>(rest % per_axis);
        rest /= per_axis;
        x[d] = static_cast<S>(support * rule.nodes[n]);
        weight *= rule.weights[n];
      }
      const sph::Vec<S, D> grad = sph::gradient(kernel, x);
      for (int d = 0; d < D; ++d) {
        total[static_cast<std::size_t>(d)] += weight * static_cast<double>(grad[d]);
        total_magnitude += weight * std::fabs(static_cast<double>(grad[d]));
      }
    }
    REQUIRE(total_magnitude > 0);
    for (int d = 0; d < D; ++d) {
      INFO("h = " << h << ", component " << d << ": " << total[static_cast<std::size_t>(d)]
                  << " of " << total_magnitude);
      CHECK(std::fabs(total[static_cast<std::size_t>(d)]) < 1e-12 * total_magnitude);
    }

    // int x_i dW/dx_j dV = -delta_ij int W dV = -delta_ij (integration by parts). For a radial
    // kernel the diagonal is (1/D) int r^2 grad_factor(r) dV; this ties grad_factor to w.
    const double diagonal =
        radial_integral(kernel, [&](double r) { return r * r * grad_factor_at(kernel, r); }) / D;
    INFO("h = " << h << ", first moment of grad W + 1 = " << diagonal + 1.0);
    CHECK(std::fabs(diagonal + 1.0) < quadrature_tolerance<S>);
  }
}
TEST_CASE_TEMPLATE_APPLY(kernel_gradient_integral, AllKernels);

TEST_CASE_TEMPLATE_DEFINE("kernel grad_factor times r matches a central difference of w", K,
                          kernel_finite_difference) {
  using S = typename K::scalar_type;
  // Step and tolerance balance truncation O(step^2) against round-off O(eps / step); the error
  // is measured relative to max |dW/dr| over the support.
  constexpr double relative_step = std::is_same_v<S, double> ? 1e-5 : 3e-3;
  constexpr double tolerance = std::is_same_v<S, double> ? 1e-7 : 5e-4;
  constexpr int samples = 400;
  for (const double h : smoothing_lengths) {
    const K kernel(static_cast<S>(h));
    std::vector<double> analytic;
    std::vector<double> difference;
    double slope_scale = 0;
    for (int i = 1; i < samples; ++i) {
      const S r = static_cast<S>(2.0 * h * i / samples);
      const S delta = static_cast<S>(relative_step * h);
      const S r_plus = r + delta;
      const S r_minus = r - delta;
      difference.push_back((w_at(kernel, r_plus) - w_at(kernel, r_minus)) /
                           (static_cast<double>(r_plus) - static_cast<double>(r_minus)));
      analytic.push_back(static_cast<double>(r) * grad_factor_at(kernel, r));
      slope_scale = std::max(slope_scale, std::fabs(analytic.back()));
    }
    double worst = 0;
    for (std::size_t i = 0; i < analytic.size(); ++i) {
      worst = std::max(worst, std::fabs(analytic[i] - difference[i]) / slope_scale);
    }
    INFO("h = " << h << ", worst relative error " << worst);
    CHECK(worst < tolerance);
    CHECK(std::isfinite(grad_factor_at(kernel, 0.0)));
    CHECK(grad_factor_at(kernel, 0.0) < 0.0);
  }
}
TEST_CASE_TEMPLATE_APPLY(kernel_finite_difference, AllKernels);

TEST_CASE_TEMPLATE_DEFINE("kernel is non-negative and exactly zero at and outside its support", K,
                          kernel_support) {
  using S = typename K::scalar_type;
  constexpr int D = K::dimension;
  for (const double h : smoothing_lengths) {
    const K kernel(static_cast<S>(h));
    const S support = kernel.support_radius();
    CHECK(kernel.h() == static_cast<S>(h));
    CHECK(support == K::kappa * kernel.h());

    int violations = 0;
    for (int i = 0; i <= 3000; ++i) {
      const S r = static_cast<S>(3.0 * h * i / 3000);
      const bool valid = kernel.w(r) >= S(0) && std::isfinite(kernel.w(r)) &&
                         std::isfinite(kernel.grad_factor(r));
      violations += valid ? 0 : 1;
    }
    INFO("h = " << h << ": samples of r in [0, 3h] with W < 0 or a non-finite value");
    CHECK(violations == 0);
    CHECK(kernel.w(S(0)) > S(0));
    CHECK(kernel.w(std::nextafter(support, S(0))) > S(0));

    const std::array<S, 5> outside{support, std::nextafter(support, S(2) * support),
                                   S(1.5) * support, S(10) * support, S(1e6) * support};
    for (const S r : outside) {
      INFO("r = " << r);
      CHECK(kernel.w(r) == S(0));
      CHECK(kernel.grad_factor(r) == S(0));
      sph::Vec<S, D> rij = sph::Vec<S, D>::Zero();
      rij[D - 1] = r;
      CHECK(sph::value(kernel, rij) == S(0));
      CHECK(sph::gradient(kernel, rij) == sph::Vec<S, D>::Zero());
    }

    // The free functions evaluate from the distance vector r_ab = r_a - r_b.
    sph::Vec<S, D> rij = sph::Vec<S, D>::Constant(static_cast<S>(0.4 * h));
    const S r = rij.norm();
    CHECK(sph::value(kernel, rij) == kernel.w(r));
    const sph::Vec<S, D> grad = sph::gradient(kernel, rij);
    for (int d = 0; d < D; ++d) {
      CHECK(grad[d] == rij[d] * kernel.grad_factor(r));
      CHECK(grad[d] < S(0));
    }
    CHECK(sph::gradient(kernel, sph::Vec<S, D>::Zero()) == sph::Vec<S, D>::Zero());
  }
}
TEST_CASE_TEMPLATE_APPLY(kernel_support, AllKernels);

TEST_CASE_TEMPLATE_DEFINE("kernel second moment matches its analytic value", K,
                          kernel_second_moment) {
  using S = typename K::scalar_type;
  constexpr int D = K::dimension;
  for (const double h : smoothing_lengths) {
    const K kernel(static_cast<S>(h));
    const double moment =
        radial_integral(kernel, [&](double r) { return r * r * w_at(kernel, r); });
    const double expected = SecondMoment<K>::over_h2[D - 1] * h * h;
    INFO("h = " << h << ", relative error of int W r^2 dV = " << moment / expected - 1.0);
    CHECK(std::fabs(moment - expected) < quadrature_tolerance<S> * expected);
  }
}
TEST_CASE_TEMPLATE_APPLY(kernel_second_moment, AllKernels);

TEST_CASE_TEMPLATE_DEFINE("kernel rejects invalid smoothing lengths", K, kernel_validation) {
  using S = typename K::scalar_type;
  const std::array<S, 5> invalid{S(0), S(-1), -std::numeric_limits<S>::min(),
                                 std::numeric_limits<S>::quiet_NaN(),
                                 std::numeric_limits<S>::infinity()};
  for (const S h : invalid) {
    INFO("h = " << h);
    CHECK_THROWS_WITH_AS(K{h}, doctest::Contains("sph: h = "), sph::invalid_argument);
  }
}
TEST_CASE_TEMPLATE_APPLY(kernel_validation, AllKernels);

TEST_CASE("kernel lattice sums approximate a partition of unity") {
  // Unit lattice (dx = 1) with a particle at the origin, h = 1.3 dx.
  const double h = 1.3;
  SUBCASE("cubic spline is within 0.3% in 2D and 3D") {
    const double sum_2d = lattice_sum(sph::CubicSpline<double, 2>(h));
    const double sum_3d = lattice_sum(sph::CubicSpline<double, 3>(h));
    INFO("cubic spline lattice sums: 2D " << sum_2d << ", 3D " << sum_3d);
    CHECK(std::fabs(sum_2d - 1.0) < 0.003);
    CHECK(std::fabs(sum_3d - 1.0) < 0.003);
  }
  SUBCASE("Wendland kernels are within 1.5% in 2D and 3D") {
    const std::array<double, 4> sums{lattice_sum(sph::WendlandC2<double, 2>(h)),
                                     lattice_sum(sph::WendlandC2<double, 3>(h)),
                                     lattice_sum(sph::WendlandC4<double, 2>(h)),
                                     lattice_sum(sph::WendlandC4<double, 3>(h))};
    for (const double sum : sums) {
      INFO("Wendland lattice sum (C2 2D, C2 3D, C4 2D, C4 3D): " << sum);
      CHECK(std::fabs(sum - 1.0) < 0.015);
    }
  }
  SUBCASE("Wendland C2 overshoots and converges monotonically as h / dx grows") {
    const std::array<double, 4> ratios{1.3, 1.6, 2.0, 2.5};
    double previous_2d = std::numeric_limits<double>::infinity();
    double previous_3d = std::numeric_limits<double>::infinity();
    for (const double ratio : ratios) {
      const double error_2d = lattice_sum(sph::WendlandC2<double, 2>(ratio)) - 1.0;
      const double error_3d = lattice_sum(sph::WendlandC2<double, 3>(ratio)) - 1.0;
      INFO("h / dx = " << ratio << ": sum - 1 = " << error_2d << " (2D), " << error_3d << " (3D)");
      CHECK(error_2d > 0.0);
      CHECK(error_3d > 0.0);
      CHECK(error_2d < previous_2d);
      CHECK(error_3d < previous_3d);
      previous_2d = error_2d;
      previous_3d = error_3d;
    }
  }
}
