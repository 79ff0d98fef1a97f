#pragma once
/// \file
/// A transducer's time window: the mean of a reading over the last W seconds, from readings
/// taken at every step of a run.
#include <cmath>
#include <cstddef>
#include <deque>
#include <sph/core/error.hpp>
#include <sph/io/checkpoint.hpp>
#include <string>
#include <vector>

namespace sph {

/// The mean of a signal p(t) over the window (t_n - W, t_n] that ends at its latest reading
/// t_n, from readings (t_k, p_k) at increasing times (a solver's steps):
///   mean = 1 / (t_n - a) * sum over the readings' intervals in [a, t_n] of the trapezoid rule,
/// with a = max(t_n - W, t_0) and p linear between readings (exact for a linear signal; the
/// interval that a cuts is cut at the linearly interpolated p(a)). A pressure transducer
/// reports such a mean over its response time, not the instantaneous value a kernel
/// interpolation gives: SPH's impact pressures ring at the acoustic time scale h / c0, which a
/// transducer does not resolve (the MARIN series of Kleefsman et al. 2005 is sampled at about
/// 1 kHz, SPHERIC Test 2). W = 0 reports the latest reading itself. Readings older than the
/// window are dropped, except the one before it that the cut interpolates from, so memory stays
/// at the readings of one window.
class TimeWindowMean {
 public:
  /// window: W in seconds, in [0, 10]; throws sph::invalid_argument naming it otherwise.
  explicit TimeWindowMean(double window = 0) : window_(window) {
    detail::require(std::isfinite(window) && window >= 0 && window <= 10, "time window", window,
                    "must be in [0, 10] s");
  }

  /// The window W [s].
  double window() const { return window_; }

  /// Adds the reading p at time t, which must be later than the last reading's (throws
  /// sph::invalid_argument naming t otherwise) and finite.
  void add(double t, double p) {
    detail::require(std::isfinite(t) && (readings_.empty() || t > readings_.back().t), "t", t,
                    "must be finite and later than the last reading's time");
    readings_.push_back({t, p});
    // keep the newest reading at or before the window's start, for the cut
    while (readings_.size() > 1 && readings_[1].t <= t - window_) readings_.pop_front();
  }

  /// The mean over (t_n - W, t_n] of the readings so far (the latest reading when W = 0 or only
  /// one reading exists); throws sph::invalid_argument if there is no reading.
  double mean() const {
    detail::require(!readings_.empty(), "readings", 0, "must be at least one to take a mean");
    const Reading& last = readings_.back();
    if (window_ == 0 || readings_.size() == 1) return last.p;
    const double a = std::max(last.t - window_, readings_.front().t);
    double integral = 0;
    for (std::size_t k = 0; k + 1 < readings_.size(); ++k) {
      const Reading& r0 = readings_[k];
      const Reading& r1 = readings_[k + 1];
      if (r1.t <= a) continue;
      const double t0 = std::max(r0.t, a);
      const double p0 = r0.p + (r1.p - r0.p) * (t0 - r0.t) / (r1.t - r0.t);
      integral += 0.5 * (p0 + r1.p) * (r1.t - t0);
    }
    return integral / (last.t - a);
  }

  /// Writes what load() reads back: the window and the readings it holds, so that a run
  /// resumed from a checkpoint reports the same means as one that went on.
  void save(StateWriter& w) const {
    w.value(window_);
    std::vector<double> times, values;
    for (const Reading& r : readings_) {
      times.push_back(r.t);
      values.push_back(r.p);
    }
    w.values(times);
    w.values(values);
  }

  /// Restores what save() wrote; throws checkpoint_error if its window differs from this one's,
  /// or if the readings are not at increasing times. On failure this object is unchanged.
  void load(StateReader& r) {
    const double window = r.value<double>("time window");
    if (window != window_) {
      throw checkpoint_error("time window " + detail::format_value(window) +
                             " s in the checkpoint, " + detail::format_value(window_) +
                             " s here: it is part of the scene");
    }
    const auto times = r.values_up_to<double>(std::size_t(-1), "time window readings' times");
    std::vector<double> values;
    r.values(values, times.size(), "time window readings' values");
    std::deque<Reading> readings;
    for (std::size_t k = 0; k < times.size(); ++k) {
      if (!std::isfinite(times[k]) || (k > 0 && !(times[k] > times[k - 1]))) {
        throw checkpoint_error("time window readings: time " + detail::format_value(times[k]) +
                               " is not after the one before");
      }
      readings.push_back({times[k], values[k]});
    }
    readings_ = std::move(readings);
  }

 private:
  struct Reading {
    double t, p;
  };
  double window_;
  std::deque<Reading> readings_;
};

}  // namespace sph
