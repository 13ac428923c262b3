#pragma once
// The command line of fogbot-netem, a standalone impairment proxy, kept out of main() so that its
// parsing is testable.

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/network/impairment.hpp"

namespace fogbot::netsim {

/// A bad command line: main prints the message and exits with status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct NetemOptions {
  std::string listen = "127.0.0.1:47101";
  std::string upstream = "127.0.0.1:47100";
  Profile forward;  ///< --profile
  Profile back;     ///< --profile-back, default the same as --profile
  std::string forward_spec = "none";
  std::string back_spec = "none";
  uint64_t seed = 1;
  std::size_t max_pending = 20'000;
  std::optional<std::string> report_path;
  bool help = false;
};

/// Parses the arguments after the program name. Throws UsageError for unknown flags, missing
/// values and bad profiles, ports or numbers.
NetemOptions parse_netem_args(const std::vector<std::string>& args);

/// The --help text.
std::string netem_usage();

/// Runs the proxy until SIGINT or SIGTERM, then writes the report. Returns the exit status.
int run_netem(const std::vector<std::string>& args);

}  // namespace fogbot::netsim
