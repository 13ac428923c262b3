#include "edge_agent/serial_wire.hpp"

namespace fogbot::edge {
namespace {

std::uint8_t to_link(ArmRequest request) {
  switch (request) {
    case ArmRequest::none: return FOGBOT_LINK_ARM_NONE;
    case ArmRequest::grasp: return FOGBOT_LINK_ARM_GRASP;
    case ArmRequest::release: return FOGBOT_LINK_ARM_RELEASE;
    case ArmRequest::clap: return FOGBOT_LINK_ARM_CLAP;
    case ArmRequest::disco: return FOGBOT_LINK_ARM_DISCO;
  }
  return FOGBOT_LINK_ARM_NONE;
}

protocol::ArmPhase phase_of(std::uint8_t phase) {
  switch (phase) {
    case FOGBOT_LINK_PHASE_IDLE: return protocol::ArmPhase::idle;
    case FOGBOT_LINK_PHASE_MOVING: return protocol::ArmPhase::moving;
    case FOGBOT_LINK_PHASE_CLOSING: return protocol::ArmPhase::closing;
    case FOGBOT_LINK_PHASE_LIFTING: return protocol::ArmPhase::lifting;
    case FOGBOT_LINK_PHASE_HOLDING: return protocol::ArmPhase::holding;
    case FOGBOT_LINK_PHASE_RELEASING: return protocol::ArmPhase::releasing;
    case FOGBOT_LINK_PHASE_FAILED: return protocol::ArmPhase::failed;
    case FOGBOT_LINK_PHASE_PRESET: return protocol::ArmPhase::preset;
    default: return protocol::ArmPhase::idle;  // unpack refuses other values
  }
}

}  // namespace

fogbot_link_command to_link_command(const BalancerSetpoint& setpoint) {
  fogbot_link_command m{};
  m.linear_mps = setpoint.setpoint.linear_mps;
  m.yaw_rate_radps = setpoint.setpoint.yaw_rate_radps;
  m.height_m = setpoint.setpoint.height_m;
  m.arm_action = to_link(setpoint.arm.request);
  m.arm_seq = setpoint.arm.seq;
  return m;
}

RobotReport robot_report_of(const fogbot_link_state& s, std::int64_t now_us) {
  RobotReport r;
  r.time_us = now_us;
  copy_motion(s, r);
  r.fell = s.fell != 0;
  r.arm_phase = phase_of(s.arm_phase);
  r.box_grasped = s.box_grasped != 0;
  return r;
}

const char* command_state_name(std::uint8_t command_state) {
  switch (command_state) {
    case FOGBOT_LINK_COMMAND_NONE: return "none";
    case FOGBOT_LINK_COMMAND_FRESH: return "fresh";
    case FOGBOT_LINK_COMMAND_EXPIRED: return "expired";
    default: return "invalid";
  }
}

}  // namespace fogbot::edge
