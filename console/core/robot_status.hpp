#pragma once
// What the console knows about the robot: the pure summary that script conditions are judged on
// and that the screen shows. The program fills it from telemetry, pickup status and events.
#include <cstdint>
#include <string>

namespace fogbot::console {

/// Outcome of the most recent automatic pickup as far as the console has heard. pending: this console
/// sent a start and no status of that pickup has arrived yet (console/core/pickup_tracking.hpp).
enum class PickupOutcome : std::uint8_t { none, pending, running, succeeded, failed, cancelled };
const char* to_string(PickupOutcome outcome);

struct RobotStatus {
  bool telemetry_seen = false;
  bool link_up = false;
  std::string liveness;  // the edge's liveness state name (e.g. "active", "expired")
  std::string mode;      // "teleop", "pickup", "estop", "fallen", ...
  bool estopped = false;
  bool fell = false;
  bool box_grasped = false;
  double linear_mps = 0;
  double yaw_rate_radps = 0;
  double height_m = 0;
  double lean_rad = 0;
  PickupOutcome pickup = PickupOutcome::none;
  std::uint64_t pickup_id = 0;             // the pickup `pickup` refers to (its start's request id; 0 none)
  std::uint64_t superseded_pickup_id = 0;  // the one it referred to before the latest start
  std::uint64_t pickup_statuses_ignored = 0;  // statuses of another pickup than the one followed
  std::string pickup_phase;
};

}  // namespace fogbot::console
