// PickupController in phase 3 and after: box moved, hands closed, retries, back-off.
#include "server/ibvs/pickup_controller.hpp"

#include <gtest/gtest.h>

#include "tests/server/ibvs/pickup_rig.hpp"

namespace fogbot::server::ibvs {
namespace {

using testing::is_zero;
using testing::reach_grasp;
using testing::Rig;

TEST(PickupController, BoxMovedDuringGraspBacksOffAndRetries) {
  Rig rig;
  rig.start();
  reach_grasp(rig);
  // The carrier pulls the box 40 px sideways (> 2 * 10 px) for two frames captured after the commit.
  rig.now += 200'000;  // let the frames be newer than the commit
  rig.tick(359.5, 239.5, 192);
  EXPECT_EQ(rig.controller.status().phase, Phase::grasp);  // one frame is not enough
  const PickupCommand cmd = rig.tick(359.5, 239.5, 192);
  EXPECT_EQ(rig.controller.status().phase, Phase::back_off);
  EXPECT_STREQ(rig.controller.status().last_failure, "box moved during the grasp");
  EXPECT_EQ(rig.controller.status().retries, 1);
  EXPECT_TRUE(cmd.abort_grasp);
  EXPECT_FALSE(cmd.grasp);
  EXPECT_FLOAT_EQ(cmd.linear_mps, -0.15f);
  // Odometry shows 0.25 m of reversing: back to phase 1.
  rig.odom_x = -0.26;
  rig.tick(359.5, 239.5, 192);
  EXPECT_EQ(rig.controller.status().phase, Phase::approach);
  // The box is at the grasp spot again: a second commit and a success.
  rig.odom_x = 0;
  reach_grasp(rig);
  rig.controller.on_grasp_result(true, rig.now);
  EXPECT_EQ(rig.controller.status().phase, Phase::done);
  EXPECT_EQ(rig.controller.status().retries, 1);
}

TEST(PickupController, BoxLiftedByClosedHandsIsNotABoxMoved) {
  // Once the robot reports its hands closed on the box, the box rises with them: a 40 px jump of the
  // tag in the image (> 2 * 10 px, which would count as "box moved") no longer aborts the grasp.
  Rig rig;
  rig.start();
  reach_grasp(rig);
  rig.now += 200'000;
  rig.controller.on_hands_closed();
  rig.tick(319.5, 199.5, 192);
  rig.tick(319.5, 199.5, 192);
  rig.tick(319.5, 199.5, 192);
  EXPECT_EQ(rig.controller.status().phase, Phase::grasp);
  rig.controller.on_grasp_result(true, rig.now);
  EXPECT_EQ(rig.controller.status().phase, Phase::done);
}

TEST(PickupController, HandsClosedOutsideAGraspIsIgnored) {
  // A report of closed hands while approaching must not disarm the check of a later grasp.
  Rig rig;
  rig.start();
  rig.controller.on_hands_closed();
  reach_grasp(rig);
  rig.now += 200'000;
  rig.tick(359.5, 239.5, 192);
  rig.tick(359.5, 239.5, 192);
  EXPECT_EQ(rig.controller.status().phase, Phase::back_off);
}

TEST(PickupController, PitchDuringTheReachIsNotABoxMoved) {
  // The tag 40 px lower in the image (the robot pitching as its arms reach) keeps the grasp going;
  // 40 px sideways (above) does not.
  Rig rig;
  rig.start();
  reach_grasp(rig);
  rig.now += 200'000;
  rig.tick(319.5, 279.5, 192);
  rig.tick(319.5, 279.5, 192);
  rig.tick(319.5, 279.5, 192);
  EXPECT_EQ(rig.controller.status().phase, Phase::grasp);
}

TEST(PickupController, RetriesAreBounded) {
  // max_retries 1: the first failure backs off, the second ends in failed.
  PickupConfig c;
  c.max_retries = 1;
  Rig rig(c);
  rig.start();
  reach_grasp(rig);
  rig.controller.on_grasp_result(false, rig.now);
  EXPECT_EQ(rig.controller.status().phase, Phase::back_off);
  EXPECT_STREQ(rig.controller.status().last_failure, "grasp failed");
  rig.odom_x = -0.3;
  rig.step();
  EXPECT_EQ(rig.controller.status().phase, Phase::approach);
  reach_grasp(rig);
  rig.controller.on_grasp_result(false, rig.now);
  EXPECT_EQ(rig.controller.status().phase, Phase::failed);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::retries_exhausted);
  EXPECT_TRUE(rig.step().abort_grasp);
  EXPECT_TRUE(is_zero(rig.step()));
}

TEST(PickupController, GraspTimeoutAndUnexpectedReports) {
  PickupConfig c;
  c.max_retries = 0;
  c.grasp_timeout_us = 1'000'000;
  Rig rig(c);
  rig.controller.on_grasp_result(true, rig.now);  // not grasping: counted, ignored
  EXPECT_EQ(rig.controller.counters().grasp_results_unexpected, 1u);
  rig.start();
  reach_grasp(rig);
  for (int k = 0; k < 6; ++k) rig.step();  // 1.2 s > 1 s
  EXPECT_EQ(rig.controller.status().phase, Phase::failed);
  EXPECT_STREQ(rig.controller.status().last_failure, "no grasp report in time");
}

TEST(PickupController, BackOffIsBoundedInTimeWithoutOdometry) {
  // No odometry movement at all: the back-off ends after 2 * 0.25 / 0.15 + 0 + 1 s = 4.33 s.
  Rig rig;
  rig.start();
  reach_grasp(rig);
  rig.controller.on_grasp_result(false, rig.now);
  int steps = 0;
  while (rig.controller.status().phase == Phase::back_off && steps < 100) {
    rig.step();
    ++steps;
  }
  EXPECT_EQ(rig.controller.status().phase, Phase::approach);
  EXPECT_EQ(steps, 23);  // 4.33 s / 0.2 s rounded up: 22 steps reversing, the 23rd switches
}

TEST(PickupController, RestartDuringAGraspAbortsItWhateverTheNextCommand) {
  // The operator restarts during phase 3. The next step's command must carry abort_grasp once,
  // whether it is the zero command (no frame yet: waiting for the tag) or the law's (a frame pending:
  // servoing at once), and the step after it must not.
  for (const bool frame_pending : {false, true}) {
    Rig rig;
    rig.start();
    reach_grasp(rig);
    rig.start();
    if (frame_pending) rig.frame(319.5, 239.5, 150);
    const PickupCommand first = rig.step();
    EXPECT_TRUE(first.abort_grasp) << frame_pending;
    EXPECT_FALSE(first.grasp);
    EXPECT_EQ(rig.controller.status().phase, Phase::approach);
    if (frame_pending) {
      EXPECT_GT(first.linear_mps, 0.0f);  // 150 px < 192 px: the law drives forward
    } else {
      EXPECT_TRUE(is_zero(first));
    }
    rig.frame(319.5, 239.5, 150);
    EXPECT_FALSE(rig.step().abort_grasp) << frame_pending;
  }
}

}  // namespace
}  // namespace fogbot::server::ibvs
