#pragma once
// fogbot-scenario's trial runner: per trial it makes keys with fogbot-keygen, starts fogbot-server,
// two impairment proxies in-process (console -> server and edge -> server), fogbot-edge with the
// simulated robot and fogbot-console in headless playback, injects the scenario's faults, watches
// exits and memory, and collects every report into a TrialResult. See docs/scenario.md.

#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "scenario/report.hpp"
#include "sim/network/impairment.hpp"

namespace fogbot::scenario {

enum class Kind { static_pickup, carrier_pickup, teleop, faults };

/// "static", "carrier", "teleop", "faults"; parse throws std::invalid_argument.
std::string_view to_string(Kind kind);
Kind parse_kind(std::string_view text);

struct HarnessConfig {
  Kind kind = Kind::static_pickup;
  std::string profile_spec = "lan";  ///< netsim::parse_profile spec, both directions of both hops
  int trials = 1;
  int first_trial = 0;                ///< trial indices first_trial .. first_trial + trials - 1 (a rerun)
  int jobs = 1;
  uint64_t seed = 1;
  std::string bin_dir = "build/bin";  ///< fogbot-keygen, -server, -edge, -console
  std::string work_dir;               ///< trial folders (keys, scripts, logs, reports); empty: a temp dir
  uint16_t base_port = 24200;         ///< slot k uses base_port + 10 k .. + 10 k + 3 (below the
                                      ///< ephemeral range: see validate)
  double timeout_s = 0;               ///< per trial; 0: the scenario's default (see default_timeout_s)
  double time_scale = 1.0;            ///< multiplies the fault timeline and settle times (tests: < 1)
  double sample_period_s = 0.5;       ///< memory sampling
  double grace_s = 5.0;               ///< SIGTERM to SIGKILL
  int pickup_timeout_s = 60;          ///< the console's expectation for pickups
  Criteria criteria;                  ///< require_pickup is set from kind
  MemoryTrendConfig memory;
  bool verbose = true;                ///< one line per trial event on stderr
  bool trace = false;                 ///< server and edge write --trace files into the trial folder
  /// fogbot-server --worker-priority. The trials share the machine's cores with each other's
  /// simulators: idle-priority detection (the server's default, right for a machine of its own)
  /// would get almost no CPU here.
  std::string server_worker_priority = "normal";
};

/// Throws std::invalid_argument for bad values (trials/jobs < 1, a bad profile, ports that would
/// pass 65535 or overlap the ephemeral port range, non-positive scale or periods, a bin dir without
/// the programs). The trials' processes send from ephemeral ports (the kernel picks them from
/// net.ipv4.ip_local_port_range, 32768..60999 by default); a fixed trial port inside that range can
/// be taken by another trial's process, and the server then fails with "address already in use".
void validate(const HarnessConfig& config, bool check_programs = true);

/// The kernel's ephemeral port range (/proc/sys/net/ipv4/ip_local_port_range); nullopt if unreadable.
std::optional<std::pair<int, int>> ephemeral_port_range();

double default_timeout_s(Kind kind);

/// Seed of trial i: a mix of the run seed and the index, so trials differ and runs repeat.
uint64_t trial_seed(uint64_t run_seed, int index);

/// Runs one trial on port slot `slot` (blocking).
TrialResult run_trial(const HarnessConfig& config, int index, int slot);

/// Runs all trials, `jobs` at a time on distinct port slots; results in trial order. After
/// request_stop(), running trials end (failing with "interrupted") and no new one starts; only the
/// trials that ran are returned.
std::vector<TrialResult> run_trials(const HarnessConfig& config);

/// Async-signal-safe: asks running trials to wrap up (SIGINT/SIGTERM handler of fogbot-scenario).
void request_stop();
bool stop_requested();
/// Clears a stop request (tests).
void clear_stop_request();

}  // namespace fogbot::scenario
