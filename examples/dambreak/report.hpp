#pragma once
// What a run reports: its result, run.json (written with nlohmann/json) and the summary it
// prints.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sph/sph.hpp>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "metrics.hpp"
#include "options.hpp"

namespace dambreak {

/// The result of one run, as run.json reports it.
struct RunResult {
  std::string composition;
  std::string status = "completed";
  std::string diagnosis;
  double failure_time = NAN;
  double dx = 0, h = 0, c0 = 0;
  std::size_t fluid = 0, boundary = 0;
  int wall_layers = 0;  // layers of the walls and obstacles as built (setup.hpp wall_layers)
  long steps = 0;
  double simulated_time = 0;
  double wall_seconds = 0;
  double particle_steps_per_second = 0;
  double bytes_per_particle = 0;
  long mls_fallbacks = 0;
  long single_thread_steps = 0;  // steps the thread governor ran on one thread of the team
  std::vector<sph::Exclusion> exclusions;  // fluid particles removed (--exclude-max)
  std::vector<sph::Exclusion> spills;      // fluid particles that flew over the walls, removed
  sph::MonitorSettings spill;              // its spill_lo, spill_hi, spill_height
  double closest_approach = NAN, closest_approach_time = NAN;
  int threads = 1;
  bool adapt_threads = true;  // the thread governor on (off with --fixed-threads)
  int ranks = 1;              // MPI processes
  std::string checkpoint;     // the last checkpoint written ("" if none)
  // the viscosity and transport components the run was compiled with (run.hpp composes
  // NoViscosity and NoXsph where alpha and epsilon are 0 in case 13)
  std::string viscosity_component, transport_component;
  Metrics metrics;
};

/// A number as the study tables write it: 9 significant digits, "null" when not finite.
inline std::string text_number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream os;
  os << std::setprecision(9) << v;
  return os.str();
}

/// A number for run.json as text_number writes it: 9 significant digits, an integer where
/// that text is one (as "%.9g" gives "412", not "412.0"), null when not finite.
inline nlohmann::ordered_json json_number(double v) {
  if (!std::isfinite(v)) return nullptr;
  const std::string text = text_number(v);
  if (text.find_first_not_of("-0123456789") == std::string::npos) return std::stoll(text);
  return std::strtod(text.c_str(), nullptr);
}

/// A string for run.json, null when empty.
inline nlohmann::ordered_json json_text_or_null(const std::string& s) {
  if (s.empty()) return nullptr;
  return s;
}

/// run.json: the composition, the resolution, the particle counts, the run's progress and
/// speed, the removed particles, its status and the metrics, keys in this order; throws
/// std::runtime_error naming the file if it cannot be written.
inline void write_run_json(const std::filesystem::path& path, const Options& o,
                           const RunResult& r) {
  using Json = nlohmann::ordered_json;
  const auto& m = r.metrics;
  auto removals = [](const std::vector<sph::Exclusion>& list) {
    Json out = Json::array();
    for (const sph::Exclusion& e : list) {
      out.push_back({{"t", json_number(e.time)},
                     {"step", e.step},
                     {"particle", e.particle},
                     {"check", sph::to_string(e.check)},
                     {"value", json_number(e.value)}});
    }
    return out;
  };
  Json run;
  run["composition"] = {{"case", o.case_number},
                        {"integrator", o.integrator},
                        {"filter", o.filter},
                        {"viscosity", o.viscosity},
                        {"alpha", o.viscosity == "artificial" ? Json(o.alpha) : Json(nullptr)},
                        {"kernel", o.kernel},
                        {"xsph", o.xsph},
                        {"wall_factor", o.wall_factor},
                        {"shifting", o.shifting},
                        {"tensile_correction", o.tensile},
                        {"boundary", o.boundary == "mdbc" ? "modified dynamic (mDBC)" : "dynamic"},
                        {"scalar", "float"},
                        {"half", o.half},
                        {"compiled_viscosity", r.viscosity_component},
                        {"compiled_transport", r.transport_component}};
  const sph::WallPressureSettings sensor;  // what recording.hpp reads the sensors with
  nlohmann::ordered_json faces = nlohmann::ordered_json::object();
  for (const auto& sn : o.scene.sensors) faces[sn.name] = sn.face_diameter;
  run["sensor_reading"] = {
      {"method",
       "Shepard interpolation of the fluid pressure at offset_h smoothing lengths from the face "
       "along its normal (sph::wall_pressure); 0 where the kernel sum is below min_kernel_sum; "
       "with a face_diameter above 0, the area mean of such readings over the sensor's face; "
       "with a time_window above 0, each sample the mean of the readings at every step over "
       "the last time_window seconds (sph::TimeWindowMean)"},
      {"offset_h", sensor.offset_h},
      {"min_kernel_sum", sensor.min_kernel_sum},
      {"face_diameter", faces},
      {"time_window", o.scene.sensor_window}};
  run["dx"] = json_number(r.dx);
  run["h"] = json_number(r.h);
  run["c0"] = json_number(r.c0);
  run["courant"] = json_number(o.courant);
  run["particles"] = {
      {"fluid", r.fluid}, {"boundary", r.boundary}, {"total", r.fluid + r.boundary}};
  run["wall_layers"] = r.wall_layers;
  run["t_end"] = json_number(o.t_end);
  run["simulated_time"] = json_number(r.simulated_time);
  run["steps"] = r.steps;
  run["wall_seconds"] = json_number(r.wall_seconds);
  run["particle_steps_per_second"] = json_number(r.particle_steps_per_second);
  run["bytes_per_particle"] = json_number(r.bytes_per_particle);
  run["mls_fallbacks"] = r.mls_fallbacks;
  run["excluded"] = r.exclusions.size();
  run["exclusions"] = removals(r.exclusions);
  run["spill_limits"] = {
      {"x", {json_number(r.spill.spill_lo[0]), json_number(r.spill.spill_hi[0])}},
      {"y", {json_number(r.spill.spill_lo[1]), json_number(r.spill.spill_hi[1])}},
      {"height", json_number(r.spill.spill_height)}};
  run["spilled"] = r.spills.size();
  run["spills"] = removals(r.spills);
  run["closest_approach_over_dx"] = json_number(r.closest_approach);
  run["closest_approach_time"] = json_number(r.closest_approach_time);
  run["threads"] = r.threads;
  run["adapt_threads"] = r.adapt_threads;
  run["single_thread_steps"] = r.single_thread_steps;
  run["ranks"] = r.ranks;
  run["resumed_from"] = json_text_or_null(o.resume);
  run["checkpoint"] = json_text_or_null(r.checkpoint);
  run["status"] = r.status;
  run["diagnosis"] = json_text_or_null(r.diagnosis);
  run["failure_time"] = json_number(r.failure_time);
  run["metrics"] = {
      {"alignment",
       "no time shift; t = 0 is the door release; simulated series interpolated linearly at "
       "the measured instants"},
      {"nrmse_h2", json_number(m.nrmse_h2)},
      {"nrmse_h4", json_number(m.nrmse_h4)},
      {"h2_first_above_2cm", json_number(m.h2_arrival)},
      {"measured_h2_first_above_2cm", json_number(m.measured_h2_arrival)},
      {"p1_peak", json_number(m.p1_peak)},
      {"p1_peak_time", json_number(m.p1_peak_time)},
      {"p1_first_above_1kPa", json_number(m.p1_arrival)},
      {"measured_p1_peak", json_number(m.measured_p1_peak)},
      {"measured_p1_peak_time", json_number(m.measured_p1_peak_time)},
      {"measured_p1_first_above_1kPa", json_number(m.measured_p1_arrival)},
      {"h4_return_bore", json_number(m.h4_return)},
      {"measured_h4_return_bore", json_number(m.measured_h4_return)},
      {"h2_second_bore", json_number(m.h2_second)},
      {"measured_h2_second_bore", json_number(m.measured_h2_second)},
      {"p1_peak_10ms_mean", json_number(m.p1_peak_10ms)},
      {"measured_p1_peak_10ms_mean", json_number(m.measured_p1_peak_10ms)}};
  std::ofstream out(path);
  out << run.dump(2, ' ', false, Json::error_handler_t::replace) << '\n';
  out.close();
  if (!out) throw std::runtime_error("writing " + path.string() + " failed");
}

/// The summary of a run on standard output.
inline void print_result(const Options& o, const RunResult& r) {
  const auto& m = r.metrics;
  // The composition as compiled: case 13's alpha = 0 and XSPH epsilon = 0 compile NoViscosity,
  // which "artificial" would misname.
  Options compiled = o;
  if (r.viscosity_component == sph::NoViscosity<double>::name) compiled.viscosity = "no viscosity";
  std::cout << composition_name(compiled) << ": " << r.status << " after " << r.simulated_time
            << " s, " << r.steps << " steps, " << r.fluid << " fluid + " << r.boundary
            << " boundary particles, wall " << r.wall_seconds << " s, "
            << r.particle_steps_per_second << " particle-steps/s\n";
  if (!r.diagnosis.empty()) std::cout << "  diagnosis: " << r.diagnosis << "\n";
  if (!r.exclusions.empty()) {
    const sph::Exclusion& e = r.exclusions.front();
    std::cout << "  removed " << r.exclusions.size() << " fluid particles (--exclude-max "
              << o.exclude_max << "), the first at t = " << e.time << " s: particle " << e.particle
              << ", " << sph::to_string(e.check) << ", value " << e.value << "\n";
  }
  if (!r.spills.empty()) {
    const sph::Exclusion& e = r.spills.front();
    std::cout << "  " << r.spills.size() << " fluid particles flew over the walls and were removed"
              << ", the first at t = " << e.time << " s: particle " << e.particle << ", height "
              << e.value << " m\n";
  }
  std::cout << "  NRMSE H2 " << m.nrmse_h2 << ", H4 " << m.nrmse_h4 << "; H2 > 2 cm at "
            << m.h2_arrival << " s (measured " << m.measured_h2_arrival << "); P1 peak "
            << m.p1_peak << " Pa at " << m.p1_peak_time << " s (measured " << m.measured_p1_peak
            << " at " << m.measured_p1_peak_time << "), > 1 kPa at " << m.p1_arrival
            << " s (measured " << m.measured_p1_arrival << ")\n"
            << "  H4 return bore at " << m.h4_return << " s (measured " << m.measured_h4_return
            << "), H2 second bore at " << m.h2_second << " s (measured " << m.measured_h2_second
            << "); P1 peak of the 10 ms mean " << m.p1_peak_10ms << " Pa (measured "
            << m.measured_p1_peak_10ms << ")\n"
            << "  outputs in " << o.out << "\n";
}

}  // namespace dambreak
