#pragma once
/// \file
/// No particle shifting.
#include <sph/shifting/concepts.hpp>

namespace sph {

/// Positions are what the integrator made them: no shifting sums, no arrays.
struct NoShifting {
  static constexpr bool enabled = false;       ///< No shift, no shifting sums.
  static constexpr const char* name = "none";  ///< Short name of the component.
};

}  // namespace sph
