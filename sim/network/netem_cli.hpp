#pragma once
// fogbot-netem, a standalone impairment proxy: its command line (on fogbot::cli) and its run, kept
// out of main() so that the parsing is testable.

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>

#include "common/cli.hpp"
#include "sim/network/impairment.hpp"

namespace fogbot::netsim {

/// What the command line asks for.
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
};

/// fogbot-netem's flags. A bad flag, endpoint, profile, number or report path is refused while
/// parsing (exit status 2, the reason naming the flag).
class NetemCommandLine {
 public:
  NetemCommandLine();
  NetemCommandLine(const NetemCommandLine&) = delete;
  NetemCommandLine& operator=(const NetemCommandLine&) = delete;

  /// nullopt: run with options(). Otherwise the exit status: 0 after --help (the usage on `out`), 2
  /// after a bad command line (the reason on `err`).
  std::optional<int> parse(int argc, const char* const* argv, std::ostream& out, std::ostream& err);
  std::optional<int> parse(int argc, char** argv);

  const NetemOptions& options() const { return options_; }

 private:
  void finish();

  cli::Program program_;
  NetemOptions options_;
  std::string report_path_;
};

/// Runs the proxy until SIGINT or SIGTERM, then writes the report. Returns the exit status: 0, or 1
/// when the report cannot be written.
int run_netem(const NetemOptions& options);

}  // namespace fogbot::netsim
