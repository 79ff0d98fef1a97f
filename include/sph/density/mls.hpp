#pragma once
/// \file
/// The moving-least-squares (MLS) density filter.
#include <Eigen/Cholesky>
#include <sph/core/error.hpp>
#include <sph/density/concepts.hpp>

namespace sph {

/// Moving-least-squares density filter, first order (Dilts 1999; Colagrossi & Landrini 2003),
/// the seed paper's Eqs. (22)-(23):
///
///   rho_a = sum_b m_b W^MLS_ab,  W^MLS_ab = (beta_0(r_a) + beta(r_a) . (r_a - r_b)) W_ab,
///   [beta_0, beta] = A^-1 e_1,  A = sum_b W_ab (m_b/rho_b) [1, r_ab^T; r_ab, r_ab r_ab^T],
///
/// applied every period() steps (30 in SPHysics); reproduces a linear field exactly. Where A is
/// near singular (few neighbours, near the free surface: its reciprocal condition number below
/// min_rcond) the filter falls back to Shepard and says so. Moments are taken in units of h, so
/// that the conditioning test does not depend on units.
class MlsFilter {
 public:
  static constexpr bool reinitialises = true;  ///< A filter: re-initialises the density.
  static constexpr bool diffuses = false;      ///< No diffusion term.
  static constexpr const char* name = "mls";   ///< Short name of the component.

  /// period in steps; min_rcond: below this reciprocal condition number of A the Shepard
  /// fallback is used.
  explicit MlsFilter(int period = 30, double min_rcond = 1e-4)
      : period_(period), min_rcond_(min_rcond) {
    detail::require(period >= 1, "filter period", period, "must be >= 1 step");
    detail::require_in_range("min_rcond", min_rcond, 0.0, 1.0);
  }
  /// Steps between two applications.
  int period() const { return period_; }
  /// Reciprocal condition number of A below which a particle falls back to Shepard.
  double min_rcond() const { return min_rcond_; }

  /// The moment matrix A and the vector b = sum_b m_b W_ab [1, r_ab / h] of one particle.
  template <int D>
  struct Sums {
    /// sum_b W_ab (m_b / rho_b) [1, r_ab / h]^T [1, r_ab / h]
    Eigen::Matrix<double, D + 1, D + 1> A = Eigen::Matrix<double, D + 1, D + 1>::Zero();
    /// sum_b m_b W_ab [1, r_ab / h]
    Eigen::Matrix<double, D + 1, 1> b = Eigen::Matrix<double, D + 1, 1>::Zero();
  };
  /// Adds neighbour b.
  template <int D>
  void add(Sums<D>& s, const FilterPair<D>& p) const {
    Eigen::Matrix<double, D + 1, 1> e;
    e[0] = 1;
    e.template tail<D>() = p.r_over_h;
    s.A.noalias() += (p.w * p.volume) * e * e.transpose();
    s.b.noalias() += (p.w * p.mass) * e;
  }
  /// beta . b with beta = A^-1 e_1, or the Shepard density b_0 / A_00 where A is ill conditioned.
  template <int D>
  FilteredDensity density(const Sums<D>& s, double) const {
    const Eigen::LDLT<Eigen::Matrix<double, D + 1, D + 1>> ldlt(s.A);
    if (ldlt.info() == Eigen::Success && ldlt.rcond() >= min_rcond_) {
      const Eigen::Matrix<double, D + 1, 1> beta =
          ldlt.solve(Eigen::Matrix<double, D + 1, 1>::Unit(0));
      return {beta.dot(s.b)};
    }
    return {s.b[0] / s.A(0, 0), true};
  }

 private:
  int period_;
  double min_rcond_;
};

}  // namespace sph
