// The edge's values on the serial link: a set-point becomes a command frame's content, a state frame a
// RobotReport, every arm request and phase mapped.
#include "edge_agent/serial_wire.hpp"

#include <gtest/gtest.h>

namespace fogbot::edge {
namespace {

TEST(SerialWire, SetpointToCommand) {
  const BalancerSetpoint sp{Setpoint{0.25F, -0.5F, 0.31F}, ArmCommand{ArmRequest::release, 12}};
  const fogbot_link_command m = to_link_command(sp);
  EXPECT_EQ(m.linear_mps, 0.25F);
  EXPECT_EQ(m.yaw_rate_radps, -0.5F);
  EXPECT_EQ(m.height_m, 0.31F);
  EXPECT_EQ(m.arm_action, FOGBOT_LINK_ARM_RELEASE);
  EXPECT_EQ(m.arm_seq, 12u);
  const std::pair<ArmRequest, int> arms[] = {{ArmRequest::none, FOGBOT_LINK_ARM_NONE},
                                             {ArmRequest::grasp, FOGBOT_LINK_ARM_GRASP},
                                             {ArmRequest::release, FOGBOT_LINK_ARM_RELEASE},
                                             {ArmRequest::clap, FOGBOT_LINK_ARM_CLAP},
                                             {ArmRequest::disco, FOGBOT_LINK_ARM_DISCO}};
  for (const auto& [request, wire] : arms) {
    EXPECT_EQ(to_link_command(BalancerSetpoint{{}, ArmCommand{request, 1}}).arm_action, wire) << to_string(request);
  }
}

TEST(SerialWire, StateToReport) {
  fogbot_link_state s{};
  s.linear_mps = 0.5F;
  s.yaw_rate_radps = 0.25F;
  s.height_m = 0.3F;
  s.lean_rad = -0.125F;
  s.pitch_rad = 0.0625F;
  s.odom_x_m = 1.0F;
  s.odom_y_m = 2.0F;
  s.odom_heading_rad = 3.0F;
  s.fell = 1;
  s.box_grasped = 1;
  s.arm_phase = FOGBOT_LINK_PHASE_HOLDING;
  const RobotReport r = robot_report_of(s, 4242);
  EXPECT_EQ(r.time_us, 4242);  // the edge's clock: the arrival time
  EXPECT_DOUBLE_EQ(r.linear_mps, 0.5);
  EXPECT_DOUBLE_EQ(r.lean_rad, -0.125);
  EXPECT_DOUBLE_EQ(r.odom_heading_rad, 3.0);
  EXPECT_TRUE(r.fell);
  EXPECT_TRUE(r.box_grasped);
  EXPECT_EQ(r.arm_phase, protocol::ArmPhase::holding);
  const std::pair<int, protocol::ArmPhase> phases[] = {
      {FOGBOT_LINK_PHASE_IDLE, protocol::ArmPhase::idle},       {FOGBOT_LINK_PHASE_MOVING, protocol::ArmPhase::moving},
      {FOGBOT_LINK_PHASE_CLOSING, protocol::ArmPhase::closing}, {FOGBOT_LINK_PHASE_LIFTING, protocol::ArmPhase::lifting},
      {FOGBOT_LINK_PHASE_HOLDING, protocol::ArmPhase::holding}, {FOGBOT_LINK_PHASE_RELEASING, protocol::ArmPhase::releasing},
      {FOGBOT_LINK_PHASE_FAILED, protocol::ArmPhase::failed},   {FOGBOT_LINK_PHASE_PRESET, protocol::ArmPhase::preset}};
  for (const auto& [wire, phase] : phases) {
    s.arm_phase = static_cast<std::uint8_t>(wire);
    EXPECT_EQ(robot_report_of(s, 0).arm_phase, phase) << wire;
  }
}

TEST(SerialWire, CommandStateNames) {
  EXPECT_STREQ(command_state_name(FOGBOT_LINK_COMMAND_NONE), "none");
  EXPECT_STREQ(command_state_name(FOGBOT_LINK_COMMAND_FRESH), "fresh");
  EXPECT_STREQ(command_state_name(FOGBOT_LINK_COMMAND_EXPIRED), "expired");
  EXPECT_STREQ(command_state_name(9), "invalid");
}

}  // namespace
}  // namespace fogbot::edge
