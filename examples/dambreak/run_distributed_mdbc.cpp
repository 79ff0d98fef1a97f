// The mDBC compositions of a run over MPI ranks (built with SPH_WITH_MPI): the symplectic
// integrator with the modified dynamic boundary, in a translation unit of their own so that
// they compile beside run_distributed.cpp's.
#include <sph/distributed/partition.hpp>

#include "run.hpp"

namespace dambreak {
RunResult run_distributed_mdbc(const Options& o) {
  return run_with_integrator<sph::Symplectic, sph::ModifiedDynamicBoundary<S, D>,
                             sph::distributed::MpiPartition<S, D>>(o, sph::Symplectic<S, D>{});
}
}  // namespace dambreak
