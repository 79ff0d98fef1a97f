#pragma once
// The metrics of a run against the measured series: NRMSE of the water heights, arrival times
// and the pressure peak (the MARIN scene's H2, H4 and P1).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/csv.hpp"
#include "scene.hpp"

namespace dambreak {

/// Time series of several probes: t and one column of values per probe.
struct Series {
  std::vector<double> t;
  std::vector<std::vector<double>> columns;
};

/// Measured series: a CSV whose first column is t [s] and whose next columns are the probes
/// the scene's [measured] columns name, in that order; lines starting with '#' or a letter
/// (a header) are skipped.
inline Series read_measured(std::istream& in, std::size_t columns) {
  Series s;
  s.columns.resize(columns);
  for (const auto& row : examples::read_csv_rows(in, columns + 1)) {
    s.t.push_back(row[0]);
    for (std::size_t k = 0; k < columns; ++k) s.columns[k].push_back(row[k + 1]);
  }
  return s;
}

/// read_measured of the file at path; throws std::runtime_error ("cannot read measured data
/// <path>") when it cannot be opened.
inline Series read_measured(const std::string& path, std::size_t columns) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read measured data " + path);
  return read_measured(in, columns);
}

/// Linear interpolation of (t, v) at time x (clamped at the ends).
inline double interpolate(const std::vector<double>& t, const std::vector<double>& v, double x) {
  if (t.empty()) return NAN;
  if (x <= t.front()) return v.front();
  if (x >= t.back()) return v.back();
  const auto it = std::upper_bound(t.begin(), t.end(), x);
  const std::size_t k = std::size_t(it - t.begin());
  const double f = (x - t[k - 1]) / (t[k] - t[k - 1]);
  return v[k - 1] + f * (v[k] - v[k - 1]);
}

/// The first t <= t_end at which v exceeds level (NaN if none).
inline double first_time_above(const std::vector<double>& t, const std::vector<double>& v,
                               double level, double t_end) {
  for (std::size_t k = 0; k < t.size() && t[k] <= t_end; ++k) {
    if (v[k] > level) return t[k];
  }
  return NAN;
}

/// The first t in [t_begin, t_end] at which v exceeds level (NaN if none).
inline double first_time_above_after(const std::vector<double>& t, const std::vector<double>& v,
                                     double level, double t_begin, double t_end) {
  for (std::size_t k = 0; k < t.size() && t[k] <= t_end; ++k) {
    if (t[k] >= t_begin && v[k] > level) return t[k];
  }
  return NAN;
}

/// The peak over [0, t_end] of the moving average of (t, v) over a centred window of width
/// `window` seconds (the mean of the samples within window/2 of each sample): what a transducer
/// of that response time would read, the same for a sampled simulation and a measurement
/// (NaN if none).
inline double averaged_peak(const std::vector<double>& t, const std::vector<double>& v,
                            double window, double t_end) {
  double best = NAN;
  std::size_t lo = 0, hi = 0;
  double sum = 0;
  for (std::size_t k = 0; k < t.size() && t[k] <= t_end; ++k) {
    while (hi < t.size() && t[hi] <= t[k] + window / 2) sum += v[hi++];
    while (t[lo] < t[k] - window / 2) sum -= v[lo++];
    const double mean = sum / double(hi - lo);
    if (std::isnan(best) || mean > best) best = mean;
  }
  return best;
}

/// Where the reflected waves are read (the timings of issue 13's table): the wave reflected
/// from the far wall back at H4 (first > 0.16 m after 2.3 s) and the second bore at H2 (first
/// > 0.2 m after 4.3 s); the pressure peak averaged over 10 ms.
inline constexpr double h4_return_level = 0.16, h4_return_after = 2.3;
inline constexpr double h2_second_level = 0.2, h2_second_after = 4.3;
inline constexpr double p1_average_window = 0.01;

/// The result of one run against the measured series; NaN where not computed.
struct Metrics {
  double nrmse_h2 = NAN, nrmse_h4 = NAN, h2_arrival = NAN;
  double p1_peak = NAN, p1_peak_time = NAN, p1_arrival = NAN;
  double measured_h2_arrival = NAN, measured_p1_peak = NAN, measured_p1_peak_time = NAN,
         measured_p1_arrival = NAN;
  double h4_return = NAN, h2_second = NAN, p1_peak_10ms = NAN;
  double measured_h4_return = NAN, measured_h2_second = NAN, measured_p1_peak_10ms = NAN;
};

/// Metrics over [0, t_end] (t_end: the time the run reached); the simulated series is
/// interpolated at the measured instants, with no time shift (t = 0 is the door release in
/// both). They need gauges named H2 and H4 and a sensor named P1 with measured columns (the
/// MARIN scene); any that is missing stays NaN (null in run.json).
inline Metrics compute_metrics(const Series& sim_h, const Series& sim_p, const Series& meas,
                               double t_end, const Scene& sc) {
  Metrics m;
  auto index_of = [](const auto& probes, const std::string& name) {
    for (std::size_t k = 0; k < probes.size(); ++k) {
      if (probes[k].name == name) return int(k);
    }
    return -1;
  };
  auto measured_column = [&](const std::string& name) {
    for (std::size_t k = 0; k < sc.measured_columns.size(); ++k) {
      if (sc.measured_columns[k] == name && k < meas.columns.size()) return int(k);
    }
    return -1;
  };
  auto nrmse = [&](int sim_col, int meas_col) {
    double sum = 0;
    long n = 0;
    for (std::size_t k = 0; k < meas.t.size() && meas.t[k] <= t_end; ++k) {
      const double d = interpolate(sim_h.t, sim_h.columns[std::size_t(sim_col)], meas.t[k]) -
                       meas.columns[std::size_t(meas_col)][k];
      sum += d * d;
      ++n;
    }
    return n ? std::sqrt(sum / double(n)) / sc.water_depth() : NAN;
  };
  const int h2 = index_of(sc.gauges, "H2"), h4 = index_of(sc.gauges, "H4");
  const int p1 = index_of(sc.sensors, "P1");
  const int mh2 = measured_column("H2"), mh4 = measured_column("H4"), mp1 = measured_column("P1");
  if (!sim_h.t.empty()) {
    if (h2 >= 0 && mh2 >= 0) m.nrmse_h2 = nrmse(h2, mh2);
    if (h4 >= 0 && mh4 >= 0) m.nrmse_h4 = nrmse(h4, mh4);
    if (h2 >= 0) {
      const auto& v = sim_h.columns[std::size_t(h2)];
      m.h2_arrival = first_time_above(sim_h.t, v, 0.02, t_end);
      m.h2_second = first_time_above_after(sim_h.t, v, h2_second_level, h2_second_after, t_end);
    }
    if (h4 >= 0) {
      m.h4_return = first_time_above_after(sim_h.t, sim_h.columns[std::size_t(h4)], h4_return_level,
                                           h4_return_after, t_end);
    }
  }
  if (mh2 >= 0) {
    const auto& v = meas.columns[std::size_t(mh2)];
    m.measured_h2_arrival = first_time_above(meas.t, v, 0.02, t_end);
    m.measured_h2_second =
        first_time_above_after(meas.t, v, h2_second_level, h2_second_after, t_end);
  }
  if (mh4 >= 0) {
    m.measured_h4_return = first_time_above_after(meas.t, meas.columns[std::size_t(mh4)],
                                                  h4_return_level, h4_return_after, t_end);
  }
  auto peak = [&](const std::vector<double>& t, const std::vector<double>& v, double& value,
                  double& when) {
    for (std::size_t k = 0; k < t.size() && t[k] <= t_end; ++k) {
      if (std::isnan(value) || v[k] > value) {
        value = v[k];
        when = t[k];
      }
    }
  };
  if (!sim_p.t.empty() && p1 >= 0) {
    peak(sim_p.t, sim_p.columns[std::size_t(p1)], m.p1_peak, m.p1_peak_time);
    m.p1_arrival = first_time_above(sim_p.t, sim_p.columns[std::size_t(p1)], 1000, t_end);
    m.p1_peak_10ms =
        averaged_peak(sim_p.t, sim_p.columns[std::size_t(p1)], p1_average_window, t_end);
  }
  if (mp1 >= 0) {
    peak(meas.t, meas.columns[std::size_t(mp1)], m.measured_p1_peak, m.measured_p1_peak_time);
    m.measured_p1_arrival = first_time_above(meas.t, meas.columns[std::size_t(mp1)], 1000, t_end);
    m.measured_p1_peak_10ms =
        averaged_peak(meas.t, meas.columns[std::size_t(mp1)], p1_average_window, t_end);
  }
  return m;
}

}  // namespace dambreak
