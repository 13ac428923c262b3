#pragma once
// The command line of fogbot-scenario on fogbot::cli (CLI11), kept out of main() so that it is
// testable: parse_cli only parses; run_cli is the whole program.

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "scenario/harness_config.hpp"

namespace fogbot::scenario {

/// What a run is asked to do.
struct CliOptions {
  HarnessConfig harness;
  std::optional<std::string> report_path;
  std::optional<std::string> table_path;  ///< the table also goes to stdout
};

/// A parsed command line: the options, or the exit status when there is nothing to run.
struct ParsedCli {
  CliOptions options;
  std::optional<int> exit_status;  ///< 0 after --help, 2 after a bad flag or value
};

/// Parses the arguments after the program name. --help prints the usage on `out`; a bad flag or
/// value prints "fogbot-scenario: reason" (naming the flag) on `err`. The programs and the ranges
/// are not checked here: validate() does that.
ParsedCli parse_cli(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

/// The whole program: parse, validate, run, write the report and table. Exit status: 0 when every
/// trial passed, 1 when one failed or the run was interrupted, 2 on a bad command line or a
/// configuration validate() refuses.
int run_cli(const std::vector<std::string>& args);

}  // namespace fogbot::scenario
