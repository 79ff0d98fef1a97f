// The Verlet compositions of a run over MPI ranks (built with SPH_WITH_MPI), in a translation
// unit of their own so that they compile beside run_distributed.cpp's.
#include <sph/distributed/partition.hpp>

#include "run.hpp"

namespace dambreak {
RunResult run_distributed_verlet(const Options& o) {
  return run_with_integrator<sph::Verlet, sph::DynamicBoundary<S>,
                             sph::distributed::MpiPartition<S, D>>(o, sph::Verlet<S, D>{});
}
}  // namespace dambreak
