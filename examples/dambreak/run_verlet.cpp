// Compositions with the verlet integrator.
#include "run.hpp"

namespace dambreak {
RunResult run_verlet(const Options& o) {
  return run_with_integrator<sph::Verlet>(o, sph::Verlet<S, D>{});
}
}  // namespace dambreak
