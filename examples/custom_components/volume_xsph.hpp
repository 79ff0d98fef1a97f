#pragma once
// A user-defined transport correction for sph: it models sph::TransportCorrection, and the
// solver's fluid pass sums its pair weight without any change to the library.
#include <concepts>
#include <sph/core/error.hpp>
#include <sph/transport/concepts.hpp>

/// XSPH with the neighbour's own volume instead of the mean density (Monaghan 1992, Annu. Rev.
/// Astron. Astrophys. 30:543, the smoothed velocity of Sec. 4):
///
///   V_a = v_a + eps sum_b (m_b / rho_b) (v_b - v_a) W_ab,
///
/// the library's Xsph uses m_b / rho_ab, rho_ab = (rho_a + rho_b) / 2 (Monaghan 1989); in weakly
/// compressible flow the two differ by the density ratio, a few parts in a thousand.
template <std::floating_point S>
class VolumeXsph {
 public:
  using scalar_type = S;
  static constexpr bool enabled = true;
  static constexpr const char* name = "volume xsph";

  /// epsilon in [0, 1].
  explicit VolumeXsph(S epsilon) : epsilon_(epsilon) {
    sph::require_in_range("volume xsph epsilon", epsilon, S(0), S(1));
  }
  /// W_ab / rho_b.
  S pair_weight(S w_ab, S, S rho_b) const { return w_ab / rho_b; }
  /// v_a + eps m sum_b (v_b - v_a) W_ab / rho_b.
  S drift(S v, S mass, S sum) const { return v + epsilon_ * mass * sum; }

 private:
  S epsilon_;
};

static_assert(sph::TransportCorrection<VolumeXsph<double>>,
              "VolumeXsph is an sph::TransportCorrection");
