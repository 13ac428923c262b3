#pragma once
// The fault plan of a trial as data: what the harness does to the running programs and when, built
// from the scenario, the trial seed and --time-scale alone. The trial runner plays it against the
// clock; nothing here starts a process or opens a socket, so each scenario's plan is unit tested.

#include <cstdint>
#include <string_view>
#include <vector>

#include "scenario/scenario_kind.hpp"

namespace fogbot::scenario {

/// One thing the harness does to a running trial.
enum class FaultAction {
  cut_console_link,      ///< the console -> server direction of the console proxy goes silent
  restore_console_link,  ///< and speaks again
  kill_server,           ///< kill -9 of the server
  restart_server,        ///< a new server on the same port (server#2); recovery is judged from here
  garbage,               ///< a garbage burst at every port (scenario/attacks.hpp)
  wrong_key,             ///< a console with a wrong operator key starts, through its own proxy
  replay,                ///< the proxies' captured datagrams are sent again
  stop_wrong_key,        ///< SIGTERM to the wrong-key console
  check_recovery,        ///< the edge and the console must have heard from the restarted server
  stop_edge,             ///< SIGTERM to the edge agent (its report is kept)
  restart_edge,          ///< a new edge agent (edge#2)
  kill_console,          ///< kill -9 of the operator console
  restart_console,       ///< a new console with the recovery script; it runs the judged script
  kill_robot_node,       ///< failover: kill -9 of the relay node the robot is attached to
  cut_robot_hop,         ///< failover: both directions of the robot's hop to its node go silent
  restore_robot_hop,     ///< and speak again (the node never died)
};

/// The action's name as the report's "faults[].what" spells it ("kill_server").
std::string_view to_string(FaultAction action);

/// One step of the plan.
struct PlannedFault {
  double at_s = 0;  ///< seconds after the first console started
  FaultAction action = FaultAction::kill_server;
};

/// Everything timed in a trial: the start-up gaps, the fault timeline and what depends on its length.
struct FaultPlan {
  double server_settle_s = 0;     ///< from the server's start to the edge's
  double edge_settle_s = 0;       ///< from the edge's start to the first console's
  bool first_console_is_main = true;  ///< false when the plan replaces the first console
  int drive_loop_s = 0;           ///< faults: the first console's drive loop (background traffic)
  double recovery_window_s = 0;   ///< faults: from restart_server to check_recovery
  uint64_t garbage_seed = 0;      ///< seeds the garbage bursts' bytes
  int drive_s = 0;                ///< failover drive and partition: the operator's one long drive
  std::vector<PlannedFault> faults;  ///< in time order (steps at the same time keep their order)
};

/// The plan of one trial. Every time (gaps, steps, the drive loop, the recovery window) is the
/// scenario's time at scale 1 multiplied by `time_scale`; the drive loop lasts at least 5 s.
/// `variant` matters for the failover scenario only. Throws std::invalid_argument when time_scale is
/// not a positive finite number.
FaultPlan make_fault_plan(Kind kind, uint64_t trial_seed, double time_scale,
                          FailoverVariant variant = FailoverVariant::drive);

/// Whether the plan has a step with this action (the trial prepares what that step needs).
bool contains(const FaultPlan& plan, FaultAction action);

}  // namespace fogbot::scenario
