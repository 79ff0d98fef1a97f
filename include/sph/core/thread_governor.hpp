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
/// the solver measures instead: every so often it runs some steps with the other choice (one
/// thread, or the full team) and keeps whichever was faster on average. Beside a busy program
/// the team's steps are mostly fast with a heavy tail of slow ones, so the averages are taken
/// over tens to hundreds of steps. Results do not depend on the number of threads, so the choice
/// changes only the speed.
#include <algorithm>
#include <cstddef>
#include <limits>
#include <sph/core/error.hpp>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace sph::detail {

/// How the governor probes and decides; the defaults are those measured in docs/performance.md
/// ("Threads on a shared machine").
struct ThreadGovernorSettings {
  /// Steps per full probe. Beside a busy program a team's step times have a fast median and a
  /// heavy tail (about one step in ten waits out scheduler time slices, up to ten times the
  /// median), so only a mean over tens of steps says whether the team is the faster choice.
  int probe_steps = 48;
  /// A probe stops after at least this many steps once it could no longer switch even if each
  /// step left were as fast as its fastest so far: on a quiet machine one thread is about twice
  /// as slow, and a full probe of it would cost as much as the rest of an interval's probing;
  /// beside a busy program a probe of the team ends at its second or third slow step.
  int early_steps = 4;
  /// The reference is the mean step time of the current choice over its last one to two blocks
  /// of this many steps, not the few steps before the probe, so that it holds the slow steps.
  long reference_block = 128;
  long first_interval = 64;  ///< steps before the first probe, and after a switch
  long max_interval = 2048;  ///< longest time between probes [steps]
  /// A probe switches when its mean is below this fraction of the reference mean.
  double switch_ratio = 0.95;
};

/// Chooses between the full team (the OpenMP default the solver was built under) and one
/// thread. Steady phases of `interval` steps alternate with probes of up to `probe_steps` steps
/// on the other choice; a probe whose mean step time is below `switch_ratio` times the mean of
/// the current choice over its last `reference_block` to 2 `reference_block` steps switches,
/// otherwise the interval doubles (up to `max_interval`), so that on a quiet machine the probes
/// cost a fraction of a percent.
class ThreadGovernor {
 public:
  /// team: the full team size (1 or less: nothing to choose, the governor stays off).
  explicit ThreadGovernor(int team = 1, ThreadGovernorSettings settings = {})
      : set_(settings), team_(std::max(team, 1)), current_(team_), interval_(set_.first_interval) {
    require(set_.early_steps >= 1, "ThreadGovernorSettings::early_steps", set_.early_steps, ">= 1");
    require(set_.probe_steps >= set_.early_steps, "ThreadGovernorSettings::probe_steps",
            set_.probe_steps, ">= early_steps");
    require(set_.reference_block >= 1, "ThreadGovernorSettings::reference_block",
            set_.reference_block, ">= 1");
    require(set_.first_interval >= 1 && set_.max_interval >= set_.first_interval,
            "ThreadGovernorSettings::first_interval", set_.first_interval,
            ">= 1 and <= max_interval");
    require(set_.switch_ratio > 0 && set_.switch_ratio <= 1, "ThreadGovernorSettings::switch_ratio",
            set_.switch_ratio, "in (0, 1]");
  }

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
      ++probe_count_;
      fastest_probe_step_ = std::min(fastest_probe_step_, seconds);
      // the probe's total if every step left were as fast as its fastest yet
      const double best_total =
          probe_sum_ + double(set_.probe_steps - probe_count_) * fastest_probe_step_;
      const bool lost = best_total >= set_.switch_ratio * reference_mean_ * set_.probe_steps;
      if (probe_count_ >= set_.early_steps && lost) {
        end_probe(false);
      } else if (probe_count_ >= set_.probe_steps) {
        end_probe(true);
      }
      return;
    }
    block_sum_ += seconds;
    if (++block_count_ == set_.reference_block) {
      previous_sum_ = block_sum_;
      previous_count_ = block_count_;
      block_sum_ = 0;
      block_count_ = 0;
    }
    if (++since_probe_ >= interval_) {
      probing_ = true;
      probe_sum_ = 0;
      probe_count_ = 0;
      fastest_probe_step_ = std::numeric_limits<double>::infinity();
      reference_mean_ = (previous_sum_ + block_sum_) / double(previous_count_ + block_count_);
    }
  }

 private:
  int other() const { return current_ == team_ ? 1 : team_; }
  void end_probe(bool faster) {
    probing_ = false;
    since_probe_ = 0;
    if (faster) {
      current_ = other();
      interval_ = set_.first_interval;
      block_sum_ = previous_sum_ = 0;
      block_count_ = previous_count_ = 0;
    } else {
      interval_ = std::min(2 * interval_, set_.max_interval);
    }
  }

  ThreadGovernorSettings set_;
  int team_;
  int current_;
  bool probing_ = false;
  long interval_;
  long since_probe_ = 0;
  double block_sum_ = 0, previous_sum_ = 0;  // the current choice's steps, this block and the last
  long block_count_ = 0, previous_count_ = 0;
  double reference_mean_ = 0;
  double probe_sum_ = 0;
  double fastest_probe_step_ = 0;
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
