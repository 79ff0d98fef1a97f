#pragma once
/// Stability monitor: the checks run after every step, and the diagnosis of the first failure.
#include <cstdint>
#include <sstream>
#include <string>

namespace sph {

/// Thresholds of the stability monitor.
struct MonitorSettings {
  double density_band = 0.3;         ///< fluid density must stay in rho0 (1 -+ band)
  double min_distance_fraction = 0.01;  ///< pairs closer than this fraction of dx fail
  double min_time_step = 1e-8;        ///< dt below this (seconds) fails
};

/// Which check fired.
enum class FailureCheck : std::uint8_t {
  non_finite,
  density_out_of_band,
  particles_too_close,
  left_domain,
  time_step_collapse,
  moved_beyond_skin
};

inline const char* to_string(FailureCheck check) {
  switch (check) {
    case FailureCheck::non_finite: return "non-finite value";
    case FailureCheck::density_out_of_band: return "density out of band";
    case FailureCheck::particles_too_close: return "particles too close";
    case FailureCheck::left_domain: return "particle left the domain";
    case FailureCheck::time_step_collapse: return "time step collapsed";
    case FailureCheck::moved_beyond_skin: return "particle moved beyond the neighbour-search skin";
  }
  return "unknown";
}

/// The diagnosis of an unstable run: when, which check, which particle (its original id, as
/// given at construction), what quantity and its value.
struct Diagnosis {
  double time = 0;
  long step = 0;
  FailureCheck check = FailureCheck::non_finite;
  std::uint32_t particle = 0;
  std::string quantity;
  double value = 0;

  std::string message() const {
    std::ostringstream os;
    os.precision(6);
    os << to_string(check) << " at t = " << time << " s (step " << step << "): particle "
       << particle << ", " << quantity << " = " << value;
    return os.str();
  }
};

}  // namespace sph
