// RobotCloudState: a robot's cloud-side state as one value. Handed over mid-pickup to a fresh relay,
// the old owner and the new one, given the same inputs, send exactly the same datagrams to the end
// of the pickup.
#include "server/robot_state.hpp"

#include <type_traits>

#include <gtest/gtest.h>

#include "server/relay.hpp"
#include "tests/server/handover_rig.hpp"

namespace fogbot::server {
namespace {

using namespace testing;

static_assert(std::is_copy_constructible_v<RobotCloudState> && std::is_copy_assignable_v<RobotCloudState>,
              "a robot's state is a value that can be handed on");

TEST(RobotCloudState, HandedOverMidPickupBothOwnersContinueIdentically) {
  RelayRig first = rig_with_pickup();
  for (int k = 0; k < 4; ++k) pickup_period(first, k);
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
  expect_same_to_the_end(first, second, 4);
  // A copy of the start request the first relay already acted on is a copy for the second as well.
  first.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  second.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  EXPECT_EQ(first.take(), second.take());
  EXPECT_EQ(second.relay.counters().pickups_started, 0u);
}

TEST(RobotCloudState, IsACopyTheFirstOwnerGoesOnWithout) {
  RelayRig rig = rig_with_pickup();
  pickup_period(rig, 0);
  const RobotCloudState before = rig.relay.export_robot(kRobot);
  const auto steps_before = before.pickup.controller().counters().steps;
  for (int k = 1; k < 5; ++k) pickup_period(rig, k);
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
