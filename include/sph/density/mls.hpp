#pragma once
/// \file
/// The moving-least-squares (MLS) density filter.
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
/// near singular (few neighbours, near the free surface) the solver falls back to Shepard and
/// counts it.
class MlsFilter {
 public:
  static constexpr bool reinitialises = true;   ///< A filter: re-initialises the density.
  static constexpr bool diffuses = false;       ///< No diffusion term.
  static constexpr const char* name = "mls";    ///< Short name of the component.

  /// period in steps; min_rcond: below this reciprocal condition number of A the Shepard
  /// fallback is used.
  explicit MlsFilter(int period = 30, double min_rcond = 1e-4)
      : period_(period), min_rcond_(min_rcond) {
    detail::require(period >= 1, "filter period", period, "must be >= 1 step");
    detail::require_in_range("min_rcond", min_rcond, 0.0, 1.0);
  }
  /// 1: first order (moving least squares).
  int order() const { return 1; }
  /// Steps between two applications.
  int period() const { return period_; }
  /// Reciprocal condition number of A below which a particle falls back to Shepard.
  double min_rcond() const { return min_rcond_; }

 private:
  int period_;
  double min_rcond_;
};

}  // namespace sph
