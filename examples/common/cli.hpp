#pragma once
// Command-line values of the example programs: numbers are read whole and strictly, so that
// "0.04x", "" or "nan" are rejected instead of being read as 0.04, 0 or NaN.
#include <cmath>
#include <cstdlib>
#include <optional>
#include <string>

namespace examples {

/// The finite number the whole of text spells (strtod syntax, leading spaces allowed), or
/// std::nullopt.
inline std::optional<double> parse_number(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (end == text.c_str() || *end != '\0' || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace examples
