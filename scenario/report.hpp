#pragma once
// What one scenario trial found, the pass criteria, and the run's JSON report and table
// (schema: docs/scenario.md). Pure: no processes, no sockets, no clock.

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenario/process.hpp"
#include "scenario/stats.hpp"

namespace fogbot::scenario {

/// One direction of one hop, from a proxy's counters ("console_to_server", "server_to_edge", ...).
struct HopCounters {
  uint64_t sent = 0;          ///< datagrams that entered the proxy
  uint64_t delivered = 0;     ///< datagrams that left it
  uint64_t lost = 0;
  uint64_t duplicated = 0;
  uint64_t reordered = 0;     ///< netem's reorder rule
  uint64_t out_of_order = 0;  ///< arrive before an earlier-sent datagram (jitter or reorder)
  uint64_t dropped = 0;       ///< queue, pending and no-client drops
  uint64_t injected = 0;      ///< replayed datagrams added by the harness
};

/// What may explain rejected datagrams at one process: counts of things the harness or the network
/// did that the receiver must reject.
struct RejectBudget {
  uint64_t garbage = 0;       ///< garbage datagrams aimed at it (any malformed reason, or bad_tag)
  uint64_t wrong_key = 0;     ///< datagrams from a sender with a wrong key (bad_tag, unknown_sender)
  uint64_t replayed = 0;      ///< replayed captures (replay, too_old)
  uint64_t duplicated = 0;    ///< duplicates made by the proxies on its inbound hops (replay)
  uint64_t out_of_order = 0;  ///< late datagrams on its inbound hops (too_old)
};

/// The rejections of `rejected` (reason -> count, reasons of protocol::Reject's to_string) that the
/// budget does not explain. Unknown reasons are never explained.
std::map<std::string, uint64_t> unexplained_rejections(const std::map<std::string, uint64_t>& rejected,
                                                       const RejectBudget& budget);

/// One child process as the report shows it.
struct ProcessRecord {
  std::string name;
  int pid = 0;
  std::optional<ExitStatus> exit;
  std::vector<int> sent_signals;
  bool crashed = false;
  bool unclean_exit = false;  ///< did not exit 0 within the grace period after our SIGTERM
  std::optional<std::string> report_path;
  bool report_expected = false;
  bool report_found = false;
  MemoryTrend memory;
};

/// Something the harness did during a trial.
struct FaultEvent {
  double at_s = 0;
  std::string what;    ///< "kill_server", "restart_server", "garbage", "wrong_key", "replay", ...
  std::string detail;
};

/// The failover scenario's facts of one trial (docs/fleet.md): what the fault hit and what the
/// edge's report says followed. Times are CLOCK_MONOTONIC seconds, as every program's report gives.
struct FailoverOutcome {
  std::string variant;                   ///< "drive", "pickup", "partition"
  uint32_t node_id = 0;                  ///< the robot's node the fault hit
  std::optional<double> fault_mono_s;    ///< when the harness killed it or cut its hop
  std::optional<uint32_t> attached_at_fault;  ///< the node the edge was attached to then
  std::optional<uint32_t> moved_to;      ///< the node the edge attached to after the fault
  std::optional<double> moved_mono_s;    ///< when the edge's first hello to it went out
  std::optional<double> control_back_s;  ///< fault to the first drive obeyed through the new node
  /// When the hit node's last command that acted arrived, after the move (seconds after it): a
  /// violation of "a robot obeys one node at a time". nullopt: none after the move.
  std::optional<double> old_node_obeyed_after_move_s;
  uint64_t old_node_dropped = 0;         ///< datagrams of the hit node the edge dropped
  bool edge_relay_seen = false;          ///< the edge report had its relay section
};

/// Where the simulated robot started, seen from the box's tag (the edge report's truth.start; the
/// "anywhere" scene draws it): distance from the tag's centre on the floor, that line's angle off the
/// tag's normal, the robot's heading off the direction to the tag (positive: turned left).
struct StartPose {
  double distance_m = 0;
  double off_normal_deg = 0;
  double bearing_deg = 0;
};

/// The bins of the summary's "by_start" (docs/scenario.md): distance from the tag, and |bearing|.
inline constexpr double kStartDistanceEdgesM[] = {0.6, 1.5, 3.0, 5.0};
inline constexpr double kStartBearingEdgesDeg[] = {0.0, 30.0, 90.0, 180.0};

/// A successful pickup's time against the physical limit (docs/scenario.md, "Time against the limit"):
/// its approach (pickup start to the first grasp) against the time the same path takes at the edge's
/// speed limits (the simulator's truth "approach"); the grasp, lift and hold count at their own time.
struct TimeAgainstLimit {
  double approach_s = 0;  ///< pickup start to the arms' first reach
  double at_limit_s = 0;  ///< the approach's path at the speed limits
  double path_m = 0;
  double rotation_rad = 0;
  /// approach_s / at_limit_s; nullopt for a path under 0.1 s at the limits (nothing to drive).
  std::optional<double> approach_ratio;
  /// pickup time / (pickup time - approach_s + at_limit_s).
  double pickup_ratio = 1;
};

struct TrialResult {
  int index = 0;
  uint64_t seed = 0;
  std::string scenario{};
  std::string profile{};
  double duration_s = 0;
  bool timed_out = false;
  // From the edge reports (summed or maxed over restarts).
  bool edge_report_seen = false;
  bool pickup_attempted = false;
  bool pickup_succeeded = false;
  std::optional<double> pickup_time_s;
  std::optional<StartPose> start;  ///< from the first edge report with a truth.start
  std::optional<TimeAgainstLimit> against_limit;  ///< a successful pickup with the edge's truth.approach
  bool fell = false;
  double peak_lean_rad = 0;
  std::map<std::string, std::vector<double>> stops_ms;  ///< cause -> latencies
  uint64_t false_stops = 0;
  // From the console report of the main script.
  std::optional<int> console_exit_code;
  uint64_t expectations_passed = 0;
  uint64_t expectations_failed = 0;
  // Datagrams.
  std::map<std::string, HopCounters> hops;
  std::map<std::string, std::map<std::string, uint64_t>> rejected;     ///< process -> reason -> n
  std::map<std::string, RejectBudget> budgets;                          ///< process -> budget
  std::map<std::string, std::map<std::string, uint64_t>> unexplained;  ///< filled by evaluate()
  std::vector<ProcessRecord> processes;
  std::vector<FaultEvent> faults;
  std::optional<FailoverOutcome> failover;  ///< the failover scenario only
  std::vector<std::string> notes;     ///< harness remarks that are not failures
  std::vector<std::string> failures;  ///< filled by evaluate(); empty = passed
  bool passed() const { return failures.empty(); }
};

/// Reads an edge agent's report (contract in docs/scenario.md) into the trial; several reports (an
/// edge restarted) accumulate. Missing "fell" or "peak_lean_rad" is noted as a failure by evaluate().
void absorb_edge_report(TrialResult& trial, const nlohmann::json& report, const std::string& process);
/// Reads the edge report's relay section into trial.failover (which names the hit node and the
/// fault's time): the move after the fault, control back, and whether the hit node was obeyed after.
void absorb_failover_report(TrialResult& trial, const nlohmann::json& edge_report);
/// Reads a console report (expectations, datagrams.rejected). `main_script`: it ran the trial's script.
void absorb_console_report(TrialResult& trial, const nlohmann::json& report, const std::string& process,
                           bool main_script);
/// Reads "datagrams.rejected" of any report into trial.rejected[process].
void absorb_rejections(TrialResult& trial, const nlohmann::json& report, const std::string& process);

/// Pass criteria of a trial.
struct Criteria {
  bool require_pickup = false;           ///< static and carrier scenarios
  bool require_console_success = true;   ///< the main script's expectations held (exit 0)
  double default_stop_bound_ms = 1000;   ///< for causes not in stop_bound_ms
  /// The pickup source (the 3 to 5 Hz cloud controller) has a window of up to 1.5 s by design
  /// (docs/edge_core.md), so its expiry is bounded separately from the 50 Hz operator's. The edge
  /// declares the link lost after 1 s without a datagram from the server (--link-timeout-ms), so
  /// a link-loss stop comes 1 s plus the one-way delay after the last command: bounded at 1.5 s.
  std::map<std::string, double> stop_bound_ms{{"window_pickup", 2000}, {"link_lost", 1500}};
  /// failover: from the fault to the first drive obeyed through the new node (docs/fleet.md's target).
  double control_back_bound_s = 2.0;
};

/// Fills trial.unexplained and trial.failures: any fall, crash, unclean exit, missing report, stop
/// over its bound, unexplained rejection, growing memory, time-out, failed pickup or script; and for
/// the failover scenario no move, control not back within its bound, or the hit node obeyed after
/// the move.
void evaluate(TrialResult& trial, const Criteria& criteria);

/// The run as a whole.
struct RunInfo {
  std::string scenario{};
  std::string profile{};
  uint64_t seed = 0;
  int trials = 0;
  int jobs = 1;
  std::string bin_dir{};
  std::string started_utc{};
  double wall_s = 0;
};

nlohmann::json to_json(const TrialResult& trial);
/// The whole run: info, every trial and a summary (success rate, pickup time and stop-latency
/// percentiles, falls, crashes, datagram totals per hop, rejections per reason, peak memory).
nlohmann::json run_report(const RunInfo& info, const std::vector<TrialResult>& trials);
/// A short fixed-width table for people.
std::string run_table(const RunInfo& info, const std::vector<TrialResult>& trials);

}  // namespace fogbot::scenario
