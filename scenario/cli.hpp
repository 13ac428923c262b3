#pragma once
// The command line of fogbot-scenario, kept out of main() so that it is testable.

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenario/harness.hpp"

namespace fogbot::scenario {

/// A bad command line: exit status 2 with the message.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CliOptions {
  HarnessConfig harness;
  std::optional<std::string> report_path;
  std::optional<std::string> table_path;  ///< the table also goes to stdout
  bool help = false;
};

/// Parses the arguments after the program name (UsageError on any problem; programs are not
/// checked here, validate() does that).
CliOptions parse_cli(const std::vector<std::string>& args);

std::string usage();

/// The whole program: parse, validate, run, write the report and table. Exit status: 0 when every
/// trial passed, 1 when one failed, 2 on a usage error.
int run_cli(const std::vector<std::string>& args);

}  // namespace fogbot::scenario
