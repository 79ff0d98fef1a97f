#pragma once
/// \file
/// No transport correction.
#include <sph/transport/concepts.hpp>

namespace sph {

/// Particles move with their own velocity: V_a = v_a.
struct NoXsph {
  static constexpr bool enabled = false;       ///< No correction sum.
  static constexpr const char* name = "none";  ///< Short name of the component.
};

}  // namespace sph
