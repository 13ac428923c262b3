#pragma once
// What the pickup controller asks of the robot for one control period.

namespace fogbot::server::ibvs {

/// One step's command. All zero means "stand still" (the edge ramps it down while balancing).
struct PickupCommand {
  float linear_mps = 0;
  float yaw_rate_radps = 0;
  float height_rate_mps = 0;
  bool grasp = false;        // level-triggered: true on every step of phase 3 until the report arrives
  bool abort_grasp = false;  // true while backing off after a box moved, and once after a cancel
};

}  // namespace fogbot::server::ibvs
