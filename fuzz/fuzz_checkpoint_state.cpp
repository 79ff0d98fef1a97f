/// Fuzz target: Solver::load_state (include/sph/solver/solver.hpp, particle_io.hpp, the
/// Verlet integrator's history) on any payload, as a checkpoint that passed its checksum
/// would hand it over. A state is loaded or refused with a checkpoint_error; a refused state
/// leaves the solver unchanged; a loaded one must step (the stability monitor may stop it)
/// without a crash, a leak or undefined behaviour.
#include <cstddef>
#include <cstdint>
#include <sph/io/checkpoint.hpp>
#include <string_view>

#include "small_solver.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const sph_fuzz::SmallSolver pristine = sph_fuzz::make_small_solver();
  sph_fuzz::SmallSolver s = pristine;
  sph::StateReader r(std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    s.load_state(r);
  } catch (const sph::checkpoint_error&) {
    if (s.time() != pristine.time() || s.fluid_count() != pristine.fluid_count()) __builtin_trap();
    return 0;
  }
  for (int k = 0; k < 3 && !s.step(); ++k) {
  }
  return 0;
}
