#pragma once
// A user-defined density filter for sph: it models sph::DensityFilter<F, D> for every D, so the
// solver's filter pass runs it without any change to the library.
#include <sph/core/error.hpp>
#include <sph/density/concepts.hpp>

/// Shepard's density re-initialisation (Colagrossi & Landrini 2003, J. Comput. Phys. 191:448)
/// in the bulk of the fluid only:
///
///   rho_a <- sum_b m_b W_ab / sum_b (m_b / rho_b) W_ab   where sum_b (m_b / rho_b) W_ab >= k,
///
/// and rho_a kept where the kernel sum is below k: near the free surface, where the support is
/// cut and the few neighbours left would decide the density. k = 0.9 keeps the particles within
/// about h of the surface as the continuity equation has them.
class BulkShepardFilter {
 public:
  static constexpr bool reinitialises = true;
  static constexpr bool diffuses = false;
  static constexpr const char* name = "bulk shepard";

  /// period >= 1: steps between two applications; min_kernel_sum in (0, 1].
  BulkShepardFilter(int period, double min_kernel_sum)
      : period_(period), min_kernel_sum_(min_kernel_sum) {
    sph::require(period >= 1, "bulk shepard period", period, "must be >= 1 step");
    sph::require(min_kernel_sum > 0 && min_kernel_sum <= 1, "bulk shepard min_kernel_sum",
                 min_kernel_sum, "must be in (0, 1]");
  }
  int period() const { return period_; }

  template <int D>
  struct Sums {
    double mass_w = 0;    ///< sum_b m_b W_ab
    double volume_w = 0;  ///< sum_b (m_b / rho_b) W_ab, the kernel sum
  };
  template <int D>
  void add(Sums<D>& s, const sph::FilterPair<D>& p) const {
    s.mass_w += p.mass * p.w;
    s.volume_w += p.volume * p.w;
  }
  /// The Shepard density in the bulk; rho itself (fell_back) where the support is cut.
  template <int D>
  sph::FilteredDensity density(const Sums<D>& s, double rho) const {
    if (s.volume_w < min_kernel_sum_) return {rho, true};
    return {s.mass_w / s.volume_w};
  }

 private:
  int period_;
  double min_kernel_sum_;
};

static_assert(sph::DensityFilter<BulkShepardFilter, 2> && sph::DensityFilter<BulkShepardFilter, 3>,
              "BulkShepardFilter is an sph::DensityFilter in 2D and 3D");
