#include "scenario/fault_plan.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fogbot::scenario {
namespace {

// The teleop course's first leg lasts 4 s (scenario/scripts.cpp): 2.5 s after the console started,
// its datagrams stop reaching the server for 1.5 s, so the edge must stop on its own (a liveness
// stop-latency probe).
void plan_link_cut(FaultPlan& plan) {
  plan.faults = {{2.5, FaultAction::cut_console_link}, {4.0, FaultAction::restore_console_link}};
}

// The server is killed and restarted first, so that the faults after it reach server#2, whose report
// (rejections by reason) survives to the end of the trial. The replay at 14 s sends captures from
// before the restart too: the new server's replay window is fresh, so they test its key check.
void plan_faults(FaultPlan& plan) {
  plan.faults = {
      {3, FaultAction::kill_server},      {5, FaultAction::restart_server}, {8, FaultAction::garbage},
      {10, FaultAction::wrong_key},       {14, FaultAction::replay},        {15, FaultAction::stop_wrong_key},
      {17, FaultAction::check_recovery},  {17, FaultAction::stop_edge},     {18, FaultAction::restart_edge},
      {22, FaultAction::kill_console},    {24, FaultAction::restart_console},
  };
  plan.first_console_is_main = false;
  plan.drive_loop_s = 30;
  plan.recovery_window_s = 17 - 5;
}

// The failover scenario (docs/fleet.md). The operator drives in a slow circle for 16 s from about
// 1 s after its start; the robot's node is killed (or its hop cut) 6 s in, mid-drive. A pickup's
// node is killed 4 to 10 s after the console started (the seed says when): the pickup starts about
// 1 s in and its approach (phase 1) and height alignment (phase 2) last 12 s or more. A cut hop comes
// back after 2 s: the edge has moved after its 1 s link time-out, the old node still holds the
// robot's session (3 s), so what it relays then reaches the edge, which must not obey it.
void plan_failover(FaultPlan& plan, FailoverVariant variant, uint64_t trial_seed) {
  plan.server_settle_s = 1.0;  // the nodes connect to the NATS cluster and read their buckets
  switch (variant) {
    case FailoverVariant::drive:
      plan.drive_s = 16;
      plan.faults = {{6, FaultAction::kill_robot_node}};
      break;
    case FailoverVariant::pickup: {
      const double at_s = 4.0 + static_cast<double>((trial_seed * 0x9E3779B97F4A7C15ULL) >> 40U) /
                                    static_cast<double>(1ULL << 24U) * 6.0;
      plan.faults = {{at_s, FaultAction::kill_robot_node}};
      break;
    }
    case FailoverVariant::partition:
      plan.drive_s = 16;
      plan.faults = {{6, FaultAction::cut_robot_hop}, {8, FaultAction::restore_robot_hop}};
      break;
  }
}

}  // namespace

std::string_view to_string(FaultAction action) {
  switch (action) {
    case FaultAction::cut_console_link: return "cut_console_link";
    case FaultAction::restore_console_link: return "restore_console_link";
    case FaultAction::kill_server: return "kill_server";
    case FaultAction::restart_server: return "restart_server";
    case FaultAction::garbage: return "garbage";
    case FaultAction::wrong_key: return "wrong_key";
    case FaultAction::replay: return "replay";
    case FaultAction::stop_wrong_key: return "stop_wrong_key";
    case FaultAction::check_recovery: return "check_recovery";
    case FaultAction::stop_edge: return "stop_edge";
    case FaultAction::restart_edge: return "restart_edge";
    case FaultAction::kill_console: return "kill_console";
    case FaultAction::restart_console: return "restart_console";
    case FaultAction::kill_robot_node: return "kill_robot_node";
    case FaultAction::cut_robot_hop: return "cut_robot_hop";
    case FaultAction::restore_robot_hop: return "restore_robot_hop";
  }
  return "?";
}

FaultPlan make_fault_plan(Kind kind, uint64_t trial_seed, double time_scale, FailoverVariant variant) {
  if (!(time_scale > 0) || !std::isfinite(time_scale)) {
    throw std::invalid_argument("time_scale must be a positive number");
  }
  FaultPlan plan;
  // The server binds and loads its keys, the edge starts its simulation, before the next one starts.
  plan.server_settle_s = 0.5;
  plan.edge_settle_s = 0.5;
  plan.garbage_seed = trial_seed ^ 0x6A5BA6EULL;
  switch (kind) {
    case Kind::static_pickup:
    case Kind::turned_pickup:
    case Kind::anywhere_pickup:
    case Kind::carrier_pickup: break;
    case Kind::teleop: plan_link_cut(plan); break;
    case Kind::faults: plan_faults(plan); break;
    case Kind::failover: plan_failover(plan, variant, trial_seed); break;
  }
  plan.server_settle_s *= time_scale;
  plan.edge_settle_s *= time_scale;
  plan.recovery_window_s *= time_scale;
  for (auto& step : plan.faults) step.at_s *= time_scale;
  if (plan.drive_s > 0) plan.drive_s = static_cast<int>(std::max(5.0, plan.drive_s * time_scale));
  if (plan.drive_loop_s > 0) {
    plan.drive_loop_s = static_cast<int>(std::max(5.0, plan.drive_loop_s * time_scale));
  }
  return plan;
}

bool contains(const FaultPlan& plan, FaultAction action) {
  return std::any_of(plan.faults.begin(), plan.faults.end(), [&](const PlannedFault& f) { return f.action == action; });
}

}  // namespace fogbot::scenario
