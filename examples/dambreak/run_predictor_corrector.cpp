// Compositions with the predictor-corrector integrator.
#include "run.hpp"

namespace dambreak {
RunResult run_predictor_corrector(const Options& o) {
  return run_with_integrator<sph::PredictorCorrector>(o, sph::PredictorCorrector<S, D>{});
}
}  // namespace dambreak
