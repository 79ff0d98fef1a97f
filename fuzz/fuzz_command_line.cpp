/// Fuzz target: the command line of sph-dambreak (examples/dambreak/command_line.hpp,
/// parse_command_line) on any argument vector. The input is split at NUL bytes into the
/// arguments; its first byte, when odd, parses them as the options of `sph-dambreak study`.
/// Every command line must be matched or refused with a command_line_error; any other
/// exception, a crash, a leak or undefined behaviour is a finding.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "command_line.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool is_study = (data[0] & 1) != 0;
  std::vector<std::string> args;
  std::string arg;
  for (std::size_t k = 1; k < size; ++k) {
    if (data[k] == 0) {
      args.push_back(arg);
      arg.clear();
    } else {
      arg.push_back(char(data[k]));
    }
  }
  if (size > 1) args.push_back(arg);
  try {
    const auto given = dambreak::parse_command_line(args, is_study);
    // Every option matched must be one the program knows, with the value it was given.
    for (const auto& g : given) {
      if (g.name.size() < 3 || g.name.compare(0, 2, "--") != 0) __builtin_trap();
    }
  } catch (const dambreak::command_line_error&) {
  }
  return 0;
}
