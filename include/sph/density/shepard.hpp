#pragma once
/// \file
/// The Shepard density filter.
#include <sph/core/error.hpp>
#include <sph/density/concepts.hpp>

namespace sph {

/// Shepard filter (zeroth order; Colagrossi & Landrini 2003):
///
///   rho_a = sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab,
///
/// applied every period() steps; reproduces a constant density field exactly.
class ShepardFilter {
 public:
  static constexpr bool reinitialises = true;   ///< A filter: re-initialises the density.
  static constexpr bool diffuses = false;       ///< No diffusion term.
  static constexpr const char* name = "shepard";  ///< Short name of the component.

  /// period >= 1: steps between two applications (30 in SPHysics).
  explicit ShepardFilter(int period = 30) : period_(period) {
    detail::require(period >= 1, "filter period", period, "must be >= 1 step");
  }
  /// 0: zeroth order (Shepard).
  int order() const { return 0; }
  /// Steps between two applications.
  int period() const { return period_; }

 private:
  int period_;
};

}  // namespace sph
