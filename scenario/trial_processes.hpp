#pragma once
// The real programs of one trial: fogbot-keygen makes the keys, then fogbot-server, fogbot-edge
// (simulated robot) and fogbot-console (headless playback) run as child processes with their files
// in the trial folder; for the failover scenario a fleet instead: three nats-server processes (a
// JetStream cluster, its configuration files and stores in the trial folder) and three fogbot-server
// relay nodes on it. This is the one place that knows the programs' command lines; it starts,
// watches (exits, memory) and stops them, and remembers which ends the harness caused.

#include <cstdint>
#include <array>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenario/harness_config.hpp"
#include "scenario/process.hpp"
#include "scenario/trial_log.hpp"

namespace fogbot::scenario {

/// Sender ids of the trial's keys (fogbot-server is sender 1).
inline constexpr int kRobotId = 10;
inline constexpr int kOperatorId = 20;

/// One started program and what the harness did to it.
struct TrialProcess {
  std::unique_ptr<ChildProcess> process;
  std::string role;                        ///< "server", "edge", "console", "intruder", "nats"
  std::optional<std::string> report_path;  ///< its --report file
  bool main_console = false;               ///< runs the script that judges the trial
  bool sigkilled_by_us = false;
  bool terminated_by_us = false;
  bool exit_noted = false;
  /// Its age when it began serving the robot, when that was after its start: a relay node that
  /// takes the robot over at a failover builds its working set then (detection, the camera stream),
  /// so its memory warm-up counts from that age, not from its start.
  std::optional<double> serving_from_age_s;
};

/// The edge's --scene for a scenario: "static", "carrier", or "empty" (teleop, faults, and the
/// failover scenario's drive and partition; its pickup variant: "static").
std::string_view edge_scene(Kind kind, FailoverVariant variant = FailoverVariant::drive);

class TrialProcesses {
 public:
  /// The programs of trial `config`, seeded with `trial_seed`, writing into `folder`, on `ports`.
  /// Starts nothing yet.
  TrialProcesses(const HarnessConfig& config, std::filesystem::path folder, TrialPorts ports, uint64_t trial_seed,
                 const TrialLog& log, FailoverVariant variant = FailoverVariant::drive);

  /// Runs fogbot-keygen for `id` and `role` into `out` (its directory is created); throws
  /// std::runtime_error when it fails or takes over 10 s.
  void keygen(int id, const char* role, const std::filesystem::path& out);
  /// The robot's and the operator's keys in keys/ (the server's key directory).
  void make_keys();
  std::filesystem::path robot_key() const;
  std::filesystem::path operator_key() const;

  /// The fleet's relay node keys (ids 1 .. kFleetNodes, role server) in keys/.
  void make_node_keys();

  /// fogbot-server on the server port, with the trial's keys.
  void start_server();
  /// Failover: NATS server `index` of the fleet's cluster (JetStream, routes to the others), its
  /// configuration nats-<index+1>.conf and store folder nats-<index+1>.store in the trial folder.
  void start_nats(std::size_t index);
  /// Failover: waits until the NATS cluster has elected its JetStream leader (read from the servers'
  /// logs); throws std::runtime_error after `timeout_s`.
  void wait_for_nats_cluster(double timeout_s);
  /// Failover: relay node `index` (sender id index + 1) on its port and the NATS cluster.
  void start_node(std::size_t index);
  /// Failover: the process of relay node `index`, or nullptr before it started.
  TrialProcess* node(std::size_t index) { return nodes_.at(index); }
  /// fogbot-edge through the edge proxy, with the scenario's scene and the trial seed; it ends by
  /// itself 30 s after the trial's time-out at the latest.
  void start_edge();
  /// fogbot-console --headless running `script` (written to <role>-<n>.script) with `key`, to `port`.
  void start_console(const std::string& role, const std::string& script, uint16_t port,
                     const std::filesystem::path& key, bool main_console);

  /// The latest process of a role, or nullptr.
  TrialProcess* latest(const std::string& role);
  /// The latest process that runs the judged script, or nullptr (none started yet).
  TrialProcess* main_console();

  /// SIGKILL (kill -9), remembered as the harness's doing.
  void kill(TrialProcess& process);
  /// SIGTERM, up to the grace period to exit, then SIGKILL.
  void terminate(TrialProcess& process);
  /// SIGTERM to every process still running (consoles first, the server last), then the grace
  /// period for all together, then SIGKILL for any left.
  void stop_all();

  /// Samples every process's memory.
  void sample_memory();
  /// Reaps the processes that ended since the last call and logs them; returns a line for each
  /// server or edge that ended without the harness asking.
  std::vector<std::string> note_exits();

  std::deque<TrialProcess>& all() { return processes_; }
  const std::filesystem::path& folder() const { return folder_; }

 private:
  std::string program(const char* name) const;
  TrialProcess& spawn(const std::string& role, const std::string& program, std::vector<std::string> args,
                      bool main_console = false, bool with_report = true);
  [[nodiscard]] bool fleet() const { return config_.kind == Kind::failover; }

  const HarnessConfig& config_;
  std::filesystem::path folder_;
  TrialPorts ports_;
  uint64_t seed_;
  const TrialLog& log_;
  FailoverVariant variant_;
  std::deque<TrialProcess> processes_;  // a deque: pointers to entries stay valid as it grows
  std::map<std::string, int> started_per_role_;
  std::array<TrialProcess*, kFleetNodes> nodes_{};
};

}  // namespace fogbot::scenario
