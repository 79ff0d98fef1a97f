#pragma once
// The output folder of an example program.
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace examples {

/// Creates folder `dir` and its parents if missing; throws std::runtime_error
/// ("cannot create <dir>: <reason>") when that fails.
inline void create_output_folder(const std::string& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) throw std::runtime_error("cannot create " + dir + ": " + error.message());
}

}  // namespace examples
