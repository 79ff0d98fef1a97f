#pragma once
/// \file
/// How many OpenMP threads a solver's loops use, chosen step by step from measured step times.
///
/// On a machine shared with other programs a team of threads can be much slower than one
/// thread: every loop ends at a barrier, and when another process holds the core of one team
/// member the others wait there (libgomp spins, then sleeps) for a whole scheduler time slice;
/// a step has about twenty such barriers. Measured on 2 cores beside one busy process, the
/// MARIN case ran 6.5 times slower on 2 threads than alone (issue 14). No environment setting
/// can be relied on to prevent it (OMP_WAIT_POLICY is read when the OpenMP runtime loads), so
/// the solver measures instead: every so often it runs a few steps with the other choice (one
/// thread, or the full team) and keeps whichever was faster. Results do not depend on the
/// number of threads, so the choice changes only the speed.
#include <algorithm>
#include <cstddef>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sph::detail {

/// Chooses between the full team (the OpenMP default the solver was built under) and one
/// thread. Steady phases of `interval` steps alternate with probes of `window` steps on the
/// other choice; a probe whose mean step time is below `switch_ratio` times that of the window
/// before it switches, otherwise the interval doubles (up to `max_interval`), so that on a quiet
/// machine the probes cost a fraction of a percent.
class ThreadGovernor {
 public:
  static constexpr int window = 3;             ///< steps per probe, and steps it is compared with
  static constexpr long first_interval = 64;   ///< steps before the first probe, and after a switch
  static constexpr long max_interval = 2048;   ///< longest time between probes [steps]
  static constexpr double switch_ratio = 0.9;  ///< a probe must be 10 % faster to switch

  /// team: the full team size (1 or less: nothing to choose, the governor stays off).
  explicit ThreadGovernor(int team = 1) : team_(std::max(team, 1)), current_(team_) {}

  /// Threads for the next step.
  int threads() const { return probing_ ? other() : current_; }
  /// The full team size.
  int team() const { return team_; }

  /// The wall time of the step just taken with threads(); comparable: the step did the same kind
  /// of work as its neighbours (no density filter, for example), so it may be compared.
  void record(double seconds, bool comparable) {
    if (team_ == 1 || !comparable) return;
    if (probing_) {
      probe_sum_ += seconds;
      if (++probe_count_ < window) return;
      probing_ = false;
      const bool faster = probe_sum_ < switch_ratio * recent_sum();
      if (faster) {
        current_ = other();
        interval_ = first_interval;
      } else {
        interval_ = std::min(2 * interval_, max_interval);
      }
      since_probe_ = 0;
      filled_ = 0;
      return;
    }
    recent_[std::size_t(filled_ % window)] = seconds;
    ++filled_;
    if (++since_probe_ >= interval_ && filled_ >= window) {
      probing_ = true;
      probe_sum_ = 0;
      probe_count_ = 0;
    }
  }

 private:
  int other() const { return current_ == team_ ? 1 : team_; }
  double recent_sum() const {
    double sum = 0;
    for (const double s : recent_) sum += s;
    return sum;
  }

  int team_;
  int current_;
  bool probing_ = false;
  long interval_ = first_interval;
  long since_probe_ = 0;
  long filled_ = 0;
  double recent_[window] = {};
  double probe_sum_ = 0;
  int probe_count_ = 0;
};

/// Sets the OpenMP thread count of the calling thread for the lifetime of the object and
/// restores the previous one after (no effect without OpenMP).
class ThreadCountScope {
 public:
  explicit ThreadCountScope(int threads) {
#ifdef _OPENMP
    previous_ = omp_get_max_threads();
    if (threads != previous_) omp_set_num_threads(threads);
#else
    (void)threads;
#endif
  }
  ~ThreadCountScope() {
#ifdef _OPENMP
    if (omp_get_max_threads() != previous_) omp_set_num_threads(previous_);
#endif
  }
  ThreadCountScope(const ThreadCountScope&) = delete;
  ThreadCountScope& operator=(const ThreadCountScope&) = delete;

 private:
  [[maybe_unused]] int previous_ = 1;  // unused without OpenMP
};

/// The OpenMP team size a parallel region would get now (1 without OpenMP).
inline int available_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

}  // namespace sph::detail
