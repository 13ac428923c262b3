#include "edge_agent/telemetry.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace fogbot::edge {
namespace {

TickOutput tick_output() {
  TickOutput out;
  out.setpoint = Setpoint{0.25F, -0.5F, 0.4F};
  out.state = LivenessState::holding;
  out.active_source = Source::pickup;
  out.pickup_active = true;
  return out;
}

RobotReport robot_report() {
  RobotReport r;
  r.time_us = 123;
  r.linear_mps = 0.2;
  r.yaw_rate_radps = -0.4;
  r.height_m = 0.39;
  r.lean_rad = 0.01;
  r.pitch_rad = -0.02;
  r.odom_x_m = 1.5;
  r.odom_y_m = -0.5;
  r.odom_heading_rad = 0.3;
  r.fell = false;
  r.arm_phase = protocol::ArmPhase::holding;
  r.box_grasped = true;
  return r;
}

TEST(Telemetry, MapsTheTickTheRobotAndTheLinkStatistics) {
  TelemetryFacts facts;
  facts.now_us = 9'000'000;
  facts.estop_latched = true;
  facts.teleop.window_us = 62'500;  // 62.5 ms
  facts.teleop.received = 10;
  facts.teleop.lost = 1;
  facts.teleop.reordered = 2;
  facts.teleop.duplicated = 3;
  facts.teleop.stale = 4;
  facts.pickup.window_us = 1'000'000;
  facts.rejected = 17;
  const protocol::Telemetry m = to_telemetry(tick_output(), robot_report(), facts);
  EXPECT_EQ(m.robot_time_us, 9'000'000);
  EXPECT_EQ(m.liveness_state, protocol::LivenessState::holding);
  EXPECT_EQ(m.active_source, protocol::CommandSource::pickup);
  EXPECT_TRUE(m.estopped);
  EXPECT_TRUE(m.pickup_active);
  EXPECT_FALSE(m.fell);
  EXPECT_EQ(m.arm_phase, protocol::ArmPhase::holding);
  EXPECT_TRUE(m.box_grasped);
  EXPECT_FLOAT_EQ(m.linear_mps, 0.2F);
  EXPECT_FLOAT_EQ(m.yaw_rate_radps, -0.4F);
  EXPECT_FLOAT_EQ(m.height_m, 0.39F);
  EXPECT_FLOAT_EQ(m.lean_rad, 0.01F);
  EXPECT_FLOAT_EQ(m.pitch_rad, -0.02F);
  EXPECT_FLOAT_EQ(m.odom_x_m, 1.5F);
  EXPECT_FLOAT_EQ(m.odom_y_m, -0.5F);
  EXPECT_FLOAT_EQ(m.odom_heading_rad, 0.3F);
  EXPECT_FLOAT_EQ(m.setpoint_linear_mps, 0.25F);
  EXPECT_FLOAT_EQ(m.setpoint_yaw_rate_radps, -0.5F);
  EXPECT_FLOAT_EQ(m.teleop.window_ms, 62.5F);
  EXPECT_EQ(m.teleop.received, 10U);
  EXPECT_EQ(m.teleop.lost, 1U);
  EXPECT_EQ(m.teleop.reordered, 2U);
  EXPECT_EQ(m.teleop.duplicated, 3U);
  EXPECT_EQ(m.teleop.stale, 4U);
  EXPECT_FLOAT_EQ(m.pickup.window_ms, 1000.0F);
  EXPECT_EQ(m.rejected, 17U);
}

TEST(Telemetry, WithoutARobotReportTheRobotFieldsStayZero) {
  TickOutput out = tick_output();
  out.active_source.reset();
  const protocol::Telemetry m = to_telemetry(out, std::nullopt, TelemetryFacts{});
  EXPECT_FALSE(m.active_source.has_value());
  EXPECT_EQ(m.arm_phase, protocol::ArmPhase::idle);
  EXPECT_FALSE(m.box_grasped);
  EXPECT_FLOAT_EQ(m.linear_mps, 0.0F);
  EXPECT_FLOAT_EQ(m.height_m, 0.0F);
  // The set-point is the edge's own and is sent all the same.
  EXPECT_FLOAT_EQ(m.setpoint_linear_mps, 0.25F);
}

TEST(Telemetry, CountersBeyondThirtyTwoBitsSaturate) {
  TelemetryFacts facts;
  facts.teleop.received = (std::uint64_t{1} << 32) + 5;  // would wrap to 5
  facts.rejected = std::numeric_limits<std::uint64_t>::max();
  const protocol::Telemetry m = to_telemetry(tick_output(), std::nullopt, facts);
  EXPECT_EQ(m.teleop.received, std::numeric_limits<std::uint32_t>::max());
  EXPECT_EQ(m.rejected, std::numeric_limits<std::uint32_t>::max());
}

}  // namespace
}  // namespace fogbot::edge
