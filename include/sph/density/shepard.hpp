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
  static constexpr bool reinitialises = true;     ///< A filter: re-initialises the density.
  static constexpr bool diffuses = false;         ///< No diffusion term.
  static constexpr const char* name = "shepard";  ///< Short name of the component.

  /// period >= 1: steps between two applications (30 in SPHysics).
  explicit ShepardFilter(int period = 30) : period_(period) {
    detail::require(period >= 1, "filter period", period, "must be >= 1 step");
  }
  /// Steps between two applications.
  int period() const { return period_; }

  /// The two sums of one particle.
  template <int D>
  struct Sums {
    double volume_w = 0;  ///< sum_b (m_b / rho_b) W_ab
    double mass_w = 0;    ///< sum_b m_b W_ab
  };
  /// Adds neighbour b.
  template <int D>
  void add(Sums<D>& s, const FilterPair<D>& p) const {
    s.volume_w += p.w * p.volume;
    s.mass_w += p.w * p.mass;
  }
  /// sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab.
  template <int D>
  FilteredDensity density(const Sums<D>& s, double) const {
    return {s.mass_w / s.volume_w};
  }

 private:
  int period_;
};

}  // namespace sph
