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

}  // namespace fogbot::edge
