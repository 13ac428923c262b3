#pragma once
// What the robot reports about itself every balancer cycle: its sensors and its controller, never a
// simulator's truth. Both balancer backends fill it; telemetry maps it onto the wire.
#include <cstdint>

#include "protocol/messages.hpp"

namespace fogbot::edge {

struct RobotReport {
  std::int64_t time_us = 0;  ///< on the edge's clock
  double linear_mps = 0, yaw_rate_radps = 0, height_m = 0, lean_rad = 0, pitch_rad = 0;
  double odom_x_m = 0, odom_y_m = 0, odom_heading_rad = 0;
  bool fell = false;
  protocol::ArmPhase arm_phase = protocol::ArmPhase::idle;
  bool box_grasped = false;
};

/// Copies the motion fields (speeds, height, lean, pitch, odometry) from a state that names them alike
/// (sim::RobotState, protocol::BalancerState, the serial link's fogbot_link_state).
template <typename State>
void copy_motion(const State& s, RobotReport& r) {
  r.linear_mps = s.linear_mps;
  r.yaw_rate_radps = s.yaw_rate_radps;
  r.height_m = s.height_m;
  r.lean_rad = s.lean_rad;
  r.pitch_rad = s.pitch_rad;
  r.odom_x_m = s.odom_x_m;
  r.odom_y_m = s.odom_y_m;
  r.odom_heading_rad = s.odom_heading_rad;
}

}  // namespace fogbot::edge
