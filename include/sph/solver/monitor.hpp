#pragma once
/// \file
/// Stability monitor: the checks run after every step, and the diagnosis of the first failure.
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <sstream>
#include <string>

namespace sph {

/// Thresholds of the stability monitor.
struct MonitorSettings {
  double density_band = 0.3;  ///< fluid density must stay in rho0 (1 -+ band)
  /// Fluid particles that may be removed from the run, instead of stopping it, when they fail
  /// the density band or leave the domain (what DualSPHysics does with its RhopOut range and
  /// out-of-domain particles): each removal is recorded (Solver::exclusions()), the one after
  /// the last allowed stops the run as usual, and so does a failure of the last fluid particle
  /// (a run keeps at least one). 0: the first failure stops the run.
  std::size_t max_excluded = 0;
  /// Pairs closer than this fraction of dx fail; 0 (the default): off. Pairs that close are
  /// common and harmless in a splashing weakly compressible flow (the pressure term pushes
  /// them apart; see docs/solver.md), so the check is for studies that want to see them.
  double min_distance_fraction = 0;
  double min_time_step = 1e-8;  ///< dt below this (seconds) fails
  /// An open-top tank loses the water that flies over its walls, and that is physics, not a
  /// failure: a fluid particle outside [spill_lo, spill_hi] along an axis other than the last
  /// (outside the walls' footprint) while at or above spill_height along the last axis is
  /// removed and recorded (FailureCheck::spilled) without counting against max_excluded, as
  /// SPHysics and DualSPHysics remove the particles that leave their domain. Below
  /// spill_height such a particle is one that went through a wall, and the run goes on until
  /// it leaves the domain (a failure). spill_height = +inf (the default): off. Entries of
  /// spill_lo and spill_hi beyond the first D - 1 are not read.
  double spill_height = std::numeric_limits<double>::infinity();
  std::array<double, 2> spill_lo{-std::numeric_limits<double>::infinity(),
                                 -std::numeric_limits<double>::infinity()};  ///< see spill_height
  std::array<double, 2> spill_hi{std::numeric_limits<double>::infinity(),
                                 std::numeric_limits<double>::infinity()};  ///< see spill_height
};

/// Which check fired.
enum class FailureCheck : std::uint8_t {
  non_finite,           ///< a density, or a fluid position or velocity, is NaN or infinite
  density_out_of_band,  ///< a fluid density left rho0 (1 -+ density_band), or a wall's is <= 0
  particles_too_close,  ///< a fluid particle within min_distance_fraction dx of a neighbour
  left_domain,          ///< a fluid particle left the domain along a non-periodic axis
  time_step_collapse,   ///< dt below min_time_step, or not finite
  moved_beyond_skin,  ///< a fluid particle moved more than skin / 2 since the cell lists were built
  /// not a failure: a fluid particle flew over the walls (MonitorSettings::spill_height) and
  /// was removed; a Diagnosis only when it was the last fluid particle
  spilled
};

/// A short English description of check, as Diagnosis::message() uses it.
inline const char* to_string(FailureCheck check) {
  switch (check) {
    case FailureCheck::non_finite:
      return "non-finite value";
    case FailureCheck::density_out_of_band:
      return "density out of band";
    case FailureCheck::particles_too_close:
      return "particles too close";
    case FailureCheck::left_domain:
      return "particle left the domain";
    case FailureCheck::time_step_collapse:
      return "time step collapsed";
    case FailureCheck::moved_beyond_skin:
      return "particle moved beyond the neighbour-search skin";
    case FailureCheck::spilled:
      return "fluid spilled over the walls";
  }
  return "unknown";
}

/// A fluid particle removed from the run under MonitorSettings::max_excluded: when, by which
/// check, which particle (its id) and the value that failed.
struct Exclusion {
  double time = 0;                                 ///< time at the end of the step [s]
  long step = 0;                                   ///< steps taken, that one included
  FailureCheck check = FailureCheck::left_domain;  ///< density_out_of_band, left_domain or spilled
  std::uint32_t particle = 0;                      ///< the particle's id
  double value = 0;                                ///< its density, or the position
};

/// The diagnosis of an unstable run: when, which check, which particle (its original id, as
/// given at construction), what quantity and its value.
struct Diagnosis {
  double time = 0;                                ///< time at the end of the failed step [s]
  long step = 0;                                  ///< steps taken, the failed one included
  FailureCheck check = FailureCheck::non_finite;  ///< which check fired
  std::uint32_t particle = 0;                     ///< the particle's id (construction order)
  std::string quantity;                           ///< what was checked, e.g. "density"
  double value = 0;                               ///< its value
  /// Where the particle was and how fast it moved at the end of the failed step (the first
  /// `dimension` entries; `dimension` = 0: not recorded): a particle that left the domain
  /// through a wall and one that flew over it read the same otherwise.
  std::array<double, 3> position{};
  std::array<double, 3> velocity{};  ///< see position [m/s]
  int dimension = 0;                 ///< entries of position and velocity that are set

  /// One line: the check, time, step, particle, quantity and value, then where the particle
  /// was and its velocity when they were recorded.
  std::string message() const {
    std::ostringstream os;
    os.precision(6);
    os << to_string(check) << " at t = " << time << " s (step " << step << "): particle "
       << particle << ", " << quantity << " = " << value;
    if (dimension > 0) {
      auto vector = [&](const std::array<double, 3>& a) {
        os << '(';
        for (int d = 0; d < dimension; ++d) os << (d ? ", " : "") << a[std::size_t(d)];
        os << ')';
      };
      os << "; at x = ";
      vector(position);
      os << " m, v = ";
      vector(velocity);
      os << " m/s";
    }
    return os.str();
  }
};

namespace detail {

/// d with the position and velocity of particle i of store s (its x and v, one array per axis).
template <class Store>
Diagnosis located(Diagnosis d, const Store& s, std::size_t i) {
  d.dimension = int(s.x.size());
  for (std::size_t k = 0; k < s.x.size(); ++k) {
    d.position[k] = double(s.x[k][i]);
    d.velocity[k] = double(s.v[k][i]);
  }
  return d;
}

}  // namespace detail

}  // namespace sph
