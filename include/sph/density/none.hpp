#pragma once
/// No density treatment: density evolves by the continuity equation alone (Eq. 6).
#include <sph/density/concepts.hpp>

namespace sph {

struct NoDensityTreatment {
  static constexpr bool reinitialises = false;
  static constexpr bool diffuses = false;
  static constexpr const char* name = "none";
};

}  // namespace sph
