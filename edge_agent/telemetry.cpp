#include "edge_agent/telemetry.hpp"

#include <algorithm>
#include <limits>

#include "edge_agent/wire_mapping.hpp"

namespace fogbot::edge {
namespace {

std::uint32_t saturated(std::uint64_t n) {
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(n, std::numeric_limits<std::uint32_t>::max()));
}

}  // namespace

protocol::SourceLink to_source_link(const SourceStatus& status) {
  protocol::SourceLink link;
  link.window_ms = static_cast<float>(status.window_us) / 1000.0F;
  link.received = saturated(status.received);
  link.lost = saturated(status.lost);
  link.reordered = saturated(status.reordered);
  link.duplicated = saturated(status.duplicated);
  link.stale = saturated(status.stale);
  return link;
}

protocol::Telemetry to_telemetry(const TickOutput& out, const std::optional<RobotReport>& robot,
                                 const TelemetryFacts& facts) {
  protocol::Telemetry m;
  m.robot_time_us = facts.now_us;
  m.liveness_state = to_wire(out.state);
  if (out.active_source) m.active_source = to_wire(*out.active_source);
  m.estopped = facts.estop_latched;
  m.camera_stopped = facts.camera_stopped;
  m.pickup_active = out.pickup_active;
  if (robot) {
    m.fell = robot->fell;
    m.arm_phase = robot->arm_phase;
    m.box_grasped = robot->box_grasped;
    m.linear_mps = static_cast<float>(robot->linear_mps);
    m.yaw_rate_radps = static_cast<float>(robot->yaw_rate_radps);
    m.height_m = static_cast<float>(robot->height_m);
    m.lean_rad = static_cast<float>(robot->lean_rad);
    m.pitch_rad = static_cast<float>(robot->pitch_rad);
    m.odom_x_m = static_cast<float>(robot->odom_x_m);
    m.odom_y_m = static_cast<float>(robot->odom_y_m);
    m.odom_heading_rad = static_cast<float>(robot->odom_heading_rad);
  }
  m.setpoint_linear_mps = out.setpoint.linear_mps;
  m.setpoint_yaw_rate_radps = out.setpoint.yaw_rate_radps;
  m.teleop = to_source_link(facts.teleop);
  m.pickup = to_source_link(facts.pickup);
  m.rejected = saturated(facts.rejected);
  return m;
}

}  // namespace fogbot::edge
