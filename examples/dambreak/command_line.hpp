#pragma once
// The command line of sph-dambreak: the options it knows, matched by CLI11 (main.cpp checks
// their values).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <iostream>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace dambreak {

/// A command line parse_command_line refuses; what() is the message after "sph-dambreak: ",
/// e.g. "invalid --dx '': needs a value".
class command_line_error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The message bad() prints, after "sph-dambreak: ".
inline std::string invalid(const std::string& option, const std::string& value,
                           const std::string& allowed) {
  return "invalid " + option + " '" + value + "': " + allowed;
}

/// Prints "sph-dambreak: invalid <option> '<value>': <allowed>" and exits with status 2.
[[noreturn]] inline void bad(const std::string& option, const std::string& value,
                             const std::string& allowed) {
  std::cerr << "sph-dambreak: " << invalid(option, value, allowed) << "\n(see --help)\n";
  std::exit(2);
}

/// One option as given on the command line: its name and value ("" for a flag).
struct Given {
  std::string name, value;
};

/// The options of args in command-line order, one entry per occurrence, as CLI11 matches them
/// (values are checked by the caller, with this program's messages); throws command_line_error
/// on an unknown option, a missing value or a value given to a flag.
inline std::vector<Given> parse_command_line(const std::vector<std::string>& args, bool is_study) {
  CLI::App app{"sph-dambreak"};
  app.set_help_flag();  // --help prints `usage`, not CLI11's text
  app.allow_extras();   // unknown options are reported below, in this program's words
  std::vector<std::string> valued{"--case",         "--integrator",
                                  "--filter",       "--viscosity",
                                  "--kernel",       "--dx",
                                  "--shifting",     "--boundary",
                                  "--sound-speed",  "--xsph",
                                  "--particles",    "--h-over-dx",
                                  "--t-end",        "--max-steps",
                                  "--courant",      "--alpha",
                                  "--density-band", "--min-distance",
                                  "--exclude-max",  "--out",
                                  "--threads",      "--vtk-every",
                                  "--sample-every", "--scene",
                                  "--measured",     "--checkpoint-every",
                                  "--resume",       "--rebalance-above",
                                  "--tensile",      "--wall-factor"};
  std::vector<std::string> flags{"-h,--help",     "--version",       "--half",
                                 "--no-progress", "--fixed-threads", "--step-times"};
  if (is_study) {
    valued.insert(valued.end(), {"--dx-list", "--cases"});
    flags.insert(flags.end(), {"--with-delta", "--twins"});
  }
  std::set<const CLI::Option*> is_flag;
  for (const auto& name : valued) {
    app.add_option(name)->expected(1)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  }
  for (const auto& name : flags) is_flag.insert(app.add_flag(name));
  try {
    app.parse(std::vector<std::string>(args.rbegin(), args.rend()));  // CLI11 takes them reversed
  } catch (const CLI::ArgumentMismatch&) {
    // Only an option that ends the command line can lack its value.
    throw command_line_error(invalid(args.back(), "", "needs a value"));
  } catch (const CLI::ParseError& e) {
    throw command_line_error(e.what());
  }
  if (!app.remaining().empty()) {
    throw command_line_error(invalid("option", app.remaining().front(), "unknown option"));
  }
  std::vector<Given> given;
  std::map<const CLI::Option*, std::size_t> occurrence;
  for (const CLI::Option* opt : app.parse_order()) {
    const std::size_t k = occurrence[opt]++;
    const std::string& value = opt->results().at(k);
    if (!is_flag.count(opt)) {
      given.push_back({opt->get_name(), value});
    } else if (value == "true") {  // CLI11's value for a flag given without one
      given.push_back({opt->get_name(), ""});
    } else {
      throw command_line_error(invalid(opt->get_name(), value, "takes no value"));
    }
  }
  return given;
}

}  // namespace dambreak
