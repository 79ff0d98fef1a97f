#pragma once
/// Shepard filter (zeroth order; Colagrossi & Landrini 2003):
///   rho_a = sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab,
/// applied every period() steps; reproduces a constant density field exactly.
#include <sph/core/error.hpp>
#include <sph/density/concepts.hpp>

namespace sph {

class ShepardFilter {
 public:
  static constexpr bool reinitialises = true;
  static constexpr bool diffuses = false;
  static constexpr const char* name = "shepard";

  explicit ShepardFilter(int period = 30) : period_(period) {
    detail::require(period >= 1, "filter period", period, "must be >= 1 step");
  }
  int order() const { return 0; }
  int period() const { return period_; }

 private:
  int period_;
};

}  // namespace sph
