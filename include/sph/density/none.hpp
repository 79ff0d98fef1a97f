#pragma once
/// \file
/// No density treatment.
#include <sph/density/concepts.hpp>

namespace sph {

/// No density treatment: density evolves by the continuity equation alone (Eq. 6).
struct NoDensityTreatment {
  static constexpr bool reinitialises = false;  ///< Not a filter.
  static constexpr bool diffuses = false;       ///< No diffusion term.
  static constexpr const char* name = "none";   ///< Short name of the component.
};

}  // namespace sph
