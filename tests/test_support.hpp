#pragma once
// Helpers shared by the test files.
#ifdef _OPENMP
#include <omp.h>
#endif

namespace sph_test {

/// Runs the enclosing scope on one OpenMP thread (timing-independent and fast on a shared
/// 2-core machine), restoring the thread count afterwards.
class SingleThread {
 public:
  SingleThread() {
#ifdef _OPENMP
    saved_ = omp_get_max_threads();
    omp_set_num_threads(1);
#endif
  }
  ~SingleThread() {
#ifdef _OPENMP
    omp_set_num_threads(saved_);
#endif
  }
  SingleThread(const SingleThread&) = delete;
  SingleThread& operator=(const SingleThread&) = delete;

 private:
  int saved_ = 1;
};

}  // namespace sph_test
