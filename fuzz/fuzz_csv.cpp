/// Fuzz target: the measured-series CSV reader (examples/common/csv.hpp read_csv_rows, through
/// examples/dambreak/metrics.hpp read_measured) on any text, and the metrics computed from the
/// series it returns against a simulated run of the MARIN scene, as sph-dambreak does at the
/// end of a run. Nothing may crash, leak or invoke undefined behaviour.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "metrics.hpp"
#include "scene.hpp"

namespace {

/// The MARIN scene and a simulated run of it: every gauge and sensor sampled every 0.01 s
/// over 1.5 s.
struct Simulated {
  dambreak::Scene scene = dambreak::read_scene(SPH_DAMBREAK_DIR "/marin.toml");
  dambreak::Series h, p;
  Simulated() {
    h.columns.resize(scene.gauges.size());
    p.columns.resize(scene.sensors.size());
    for (int k = 0; k <= 150; ++k) {
      const double t = 0.01 * k;
      h.t.push_back(t);
      p.t.push_back(t);
      for (std::size_t c = 0; c < h.columns.size(); ++c)
        h.columns[c].push_back(0.1 * std::sin(t + c));
      for (std::size_t c = 0; c < p.columns.size(); ++c) p.columns[c].push_back(2000 * t * c);
    }
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const Simulated sim;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  const dambreak::Series measured = dambreak::read_measured(in, sim.scene.measured_columns.size());
  for (const auto& c : measured.columns) {
    if (c.size() != measured.t.size()) __builtin_trap();
  }
  volatile double sink = 0;
  for (double t_end : {1.5, 0.5}) {
    const dambreak::Metrics m = dambreak::compute_metrics(sim.h, sim.p, measured, t_end, sim.scene);
    sink = sink + m.nrmse_h2 + m.nrmse_h4 + m.measured_p1_peak + m.measured_h2_arrival;
  }
  (void)sink;
  return 0;
}
