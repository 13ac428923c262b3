// RobotCloudState: a robot's cloud-side state as one value. Handed over mid-pickup to a fresh relay,
// the old owner and the new one, given the same inputs, send exactly the same datagrams to the end
// of the pickup.
#include "server/robot_state.hpp"

#include <type_traits>

#include <gtest/gtest.h>

#include "server/relay.hpp"
#include "tests/server/vision/tag_fixture.hpp"
#include "tests/server/relay_rig.hpp"

namespace fogbot::server {
namespace {

using namespace testing;
using vision::testing::detection;
using vision::testing::square_tag;

static_assert(std::is_copy_constructible_v<RobotCloudState> && std::is_copy_assignable_v<RobotCloudState>,
              "a robot's state is a value that can be handed on");

constexpr std::int64_t kOperatorAheadUs = 250'000;
constexpr std::int64_t kRobotBehindUs = -40'000;
constexpr std::int64_t kPeriodUs = 200'000;  // 5 Hz

// The same period for any relay: telemetry, a detection of the tag drifting towards the grasp
// spot, an operator drive (ignored by the pickup, relayed as teleop), a cloud step.
std::vector<Outgoing> period(RelayRig& rig, int k, protocol::ArmPhase arms = protocol::ArmPhase::idle) {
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

RelayRig rig_with_pickup() {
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

TEST(RobotCloudState, HandedOverMidPickupBothOwnersContinueIdentically) {
  RelayRig first = rig_with_pickup();
  for (int k = 0; k < 4; ++k) period(first, k);
  ASSERT_TRUE(first.relay.export_robot(kRobot).pickup.active());
  ASSERT_NE(first.relay.export_robot(kRobot).pickup.controller().status().phase, ibvs::Phase::grasp);

  const RobotCloudState handed = first.relay.export_robot(kRobot);
  EXPECT_EQ(handed.robot_id, kRobot);
  ASSERT_TRUE(handed.route.robot.has_value());
  EXPECT_TRUE(handed.route.robot->clock.valid());
  ASSERT_EQ(handed.route.operators.size(), 2u);
  EXPECT_EQ(handed.route.operators[0].last_mode_seq, 1u);

  RelayRig second;  // a fresh relay that never saw these peers
  second.now = first.now;
  ASSERT_TRUE(second.relay.adopt_robot(handed));
  EXPECT_EQ(second.relay.sessions().size(), 3u);

  // The same inputs from here to the end of the pickup: the same datagrams, period by period.
  bool done = false;
  for (int k = 4; k < 40 && !done; ++k) {
    const auto phase = first.relay.export_robot(kRobot).pickup.controller().status().phase;
    const auto arms = phase == ibvs::Phase::grasp ? protocol::ArmPhase::holding : protocol::ArmPhase::idle;
    const auto a = period(first, k, arms);
    const auto b = period(second, k, arms);
    ASSERT_FALSE(a.empty());
    ASSERT_EQ(a, b) << "period " << k;
    done = first.relay.counters().pickups_done == 1;
  }
  EXPECT_TRUE(done);
  EXPECT_EQ(second.relay.counters().pickups_done, 1u);
  // A copy of the start request the first relay already acted on is a copy for the second as well.
  first.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  second.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  EXPECT_EQ(first.take(), second.take());
  EXPECT_EQ(second.relay.counters().pickups_started, 0u);
}

TEST(RobotCloudState, IsACopyTheFirstOwnerGoesOnWithout) {
  RelayRig rig = rig_with_pickup();
  period(rig, 0);
  const RobotCloudState before = rig.relay.export_robot(kRobot);
  const auto steps_before = before.pickup.controller().counters().steps;
  for (int k = 1; k < 5; ++k) period(rig, k);
  EXPECT_EQ(before.pickup.controller().counters().steps, steps_before);
  EXPECT_EQ(rig.relay.export_robot(kRobot).pickup.controller().counters().steps, steps_before + 4);
}

TEST(RobotCloudState, SessionsTheAdopterCannotAuthenticateAreRefused) {
  RelayRig rig = rig_with_pickup();
  RobotCloudState state = rig.relay.export_robot(kRobot);
  state.route.operators[0].session.id = 4242;  // no key for it here
  RelayRig other;
  EXPECT_FALSE(other.relay.adopt_robot(state));
  EXPECT_EQ(other.relay.sessions().size(), 2u);  // the robot and the operator it has a key for
  EXPECT_TRUE(other.relay.export_robot(kRobot).pickup.active());
  // A pickup session of another robot is not taken for this one.
  RobotCloudState mismatched = rig.relay.export_robot(kRobot);
  mismatched.robot_id = kOtherRobot;
  EXPECT_FALSE(other.relay.adopt_robot(mismatched));
}

}  // namespace
}  // namespace fogbot::server
