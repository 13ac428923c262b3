#pragma once
// A pickup that a relay runs period by period with the same inputs on any relay, for the hand-over
// tests (RobotCloudState, the pickup checkpoint): robot 10 with operators 100 and 101, the operators'
// clocks 250 ms ahead and the robot's 40 ms behind, a pickup started by operator 100.
#include <algorithm>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>

#include "tests/server/relay_rig.hpp"
#include "tests/server/vision/tag_fixture.hpp"

namespace fogbot::server::testing {

inline constexpr std::int64_t kOperatorAheadUs = 250'000;
inline constexpr std::int64_t kRobotBehindUs = -40'000;
inline constexpr std::int64_t kPeriodUs = 200'000;  // 5 Hz

/// The same period for any relay: telemetry, a detection of the tag drifting towards the grasp
/// spot, an operator drive (ignored by the pickup, relayed as teleop), a cloud step.
inline std::vector<Outgoing> pickup_period(RelayRig& rig, int k, protocol::ArmPhase arms = protocol::ArmPhase::idle) {
  using vision::testing::detection;
  using vision::testing::square_tag;
  protocol::Telemetry tel;
  tel.robot_time_us = rig.now + kRobotBehindUs;
  tel.odom_x_m = 0.01f * static_cast<float>(k);
  tel.height_m = 0.5f;
  tel.arm_phase = arms;
  tel.box_grasped = arms == protocol::ArmPhase::holding;
  rig.deliver(kRobot, tel);
  const float u = std::max(319.5f, 359.5f - 4.0f * static_cast<float>(k));
  const float size = std::min(192.0f, 150.0f + 5.0f * static_cast<float>(k));
  rig.relay.on_detection(kRobot, detection(static_cast<std::uint32_t>(k), tel.robot_time_us - 90'000,
                                           {square_tag(7, u, 239.5f, size), square_tag(3, 100, 100, 40)}),
                         rig.now, rig.out);
  rig.deliver(kSecondOperator, protocol::Stop{protocol::CommandSource::teleop, 0, static_cast<std::uint64_t>(k),
                                              rig.now + kOperatorAheadUs});
  rig.relay.on_cloud_tick(rig.now, rig.out);
  rig.now += kPeriodUs;
  return rig.take();
}

/// A relay with the robot and both operators registered and synced, and a pickup started.
inline RelayRig rig_with_pickup() {
  RelayRig rig;
  rig.robot(kRobot);
  rig.op(kOperator, kRobot);
  rig.op(kSecondOperator, kRobot);
  rig.sync(kOperator, kOperatorAheadUs);
  rig.sync(kSecondOperator, kOperatorAheadUs);
  rig.sync(kRobot, kRobotBehindUs, 60'000);
  rig.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  rig.take();
  return rig;
}

/// Runs both relays from period `from` to the end of the pickup with the same inputs (the arms holding
/// the box once the first relay's controller grasps) and expects the same datagrams from both, period
/// by period, and the pickup done on both.
inline void expect_same_to_the_end(RelayRig& first, RelayRig& second, int from) {
  bool done = false;
  for (int k = from; k < 40 && !done; ++k) {
    const auto phase = first.relay.export_robot(kRobot).pickup.controller().status().phase;
    const auto arms = phase == ibvs::Phase::grasp ? protocol::ArmPhase::holding : protocol::ArmPhase::idle;
    const auto a = pickup_period(first, k, arms);
    const auto b = pickup_period(second, k, arms);
    ASSERT_FALSE(a.empty());
    ASSERT_EQ(a, b) << "period " << k;
    done = first.relay.counters().pickups_done == 1;
  }
  EXPECT_TRUE(done);
  EXPECT_EQ(second.relay.counters().pickups_done, 1u);
}

}  // namespace fogbot::server::testing
