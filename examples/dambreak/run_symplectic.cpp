// Compositions with the symplectic integrator.
#include "run.hpp"

namespace dambreak {
RunResult run_symplectic(const Options& o) {
  return run_with_integrator<sph::Symplectic>(o, sph::Symplectic<S, D>{});
}
}  // namespace dambreak
