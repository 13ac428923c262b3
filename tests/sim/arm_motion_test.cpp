#include "sim/arm_motion.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::sim {
namespace {

using Pose = std::array<ArmAngles, 2>;

TEST(ArmMotion, MinimumJerkProfile) {
  // s(0) = 0, s(1) = 1, s(0.5) = 10/8 - 15/16 + 6/32 = 0.5; clamped outside [0, 1].
  EXPECT_DOUBLE_EQ(minimum_jerk(0.0), 0.0);
  EXPECT_DOUBLE_EQ(minimum_jerk(1.0), 1.0);
  EXPECT_DOUBLE_EQ(minimum_jerk(0.5), 0.5);
  EXPECT_DOUBLE_EQ(minimum_jerk(2.0), 1.0);
  EXPECT_DOUBLE_EQ(minimum_jerk(-1.0), 0.0);
}

TEST(ArmMotion, RejectsBadConfig) {
  ArmMotionConfig config;
  config.reach_s = 0.0;
  EXPECT_THROW(ArmSequencer{config}, std::invalid_argument);
  config = ArmMotionConfig{};
  config.grip_error_rad = 1.0;  // larger than the 0.25 rad closing travel
  EXPECT_THROW(ArmSequencer{config}, std::invalid_argument);
  config = ArmMotionConfig{};
  config.clap_count = 0;
  EXPECT_THROW(ArmSequencer{config}, std::invalid_argument);
}

/// Runs the sequencer with a "plant" that follows the targets, except that the hands stop at
/// blocked_yaw (the box) when given.
ArmPhase run(ArmSequencer& arms, int64_t& t, double seconds, bool blocked) {
  Pose measured = {ArmMotionConfig{}.idle, ArmMotionConfig{}.idle};
  const int64_t end = t + static_cast<int64_t>(seconds * 1e6);
  for (; t < end; t += 5000) {
    Pose target = arms.update(t, measured);
    for (auto& a : target) {
      if (blocked && a.yaw_rad < -0.05) a.yaw_rad = -0.05;  // hands touch the box at -0.05 rad
    }
    measured = target;
  }
  return arms.phase();
}

TEST(ArmMotion, GraspSucceedsWhenTheBoxBlocksTheHands) {
  ArmSequencer arms{ArmMotionConfig{}};
  int64_t t = 0;
  run(arms, t, 2.0, true);  // settle at idle
  ASSERT_EQ(arms.phase(), ArmPhase::idle);
  const Pose idle = {ArmMotionConfig{}.idle, ArmMotionConfig{}.idle};
  ASSERT_TRUE(arms.start(ArmAction::grasp, t, idle));
  EXPECT_EQ(arms.phase(), ArmPhase::moving);
  // Reach 1.5 s + close 1.0 s + check 0.3 s + lift 1.5 s + hold 1.0 s = 5.3 s.
  EXPECT_EQ(run(arms, t, 6.0, true), ArmPhase::holding);
  EXPECT_TRUE(arms.box_grasped());
  EXPECT_EQ(arms.counters().grasps_succeeded, 1u);
  // Clap while holding would drop the box: rejected. Release is accepted.
  EXPECT_FALSE(arms.start(ArmAction::clap, t, idle));
  EXPECT_EQ(arms.counters().actions_rejected, 1u);
  EXPECT_TRUE(arms.start(ArmAction::release, t, idle));
  EXPECT_FALSE(arms.box_grasped());
  // Lower 1.5 s + open 1.0 s + return 1.5 s = 4 s.
  EXPECT_EQ(run(arms, t, 4.5, true), ArmPhase::idle);
}

TEST(ArmMotion, GraspFailsWhenTheHandsCloseOnAir) {
  ArmSequencer arms{ArmMotionConfig{}};
  int64_t t = 0;
  run(arms, t, 2.0, false);
  const Pose idle = {ArmMotionConfig{}.idle, ArmMotionConfig{}.idle};
  ASSERT_TRUE(arms.start(ArmAction::grasp, t, idle));
  // After reach + close + check (2.8 s) the hands reached the closed target: failed, returning.
  EXPECT_EQ(run(arms, t, 3.0, false), ArmPhase::failed);
  EXPECT_FALSE(arms.box_grasped());
  EXPECT_EQ(arms.counters().grasps_failed, 1u);
  EXPECT_EQ(run(arms, t, 3.0, false), ArmPhase::idle);
  // Release with nothing held is rejected.
  EXPECT_FALSE(arms.start(ArmAction::release, t, idle));
}

TEST(ArmMotion, AReleaseDuringTheReachOrTheCloseAbortsTheGrasp) {
  for (const double after_s : {0.5, 2.0}) {  // moving (reach 1.5 s), then closing (1.5 .. 2.5 s)
    ArmSequencer arms{ArmMotionConfig{}};
    int64_t t = 0;
    run(arms, t, 2.0, true);
    const Pose idle = {ArmMotionConfig{}.idle, ArmMotionConfig{}.idle};
    ASSERT_TRUE(arms.start(ArmAction::grasp, t, idle));
    const ArmPhase before = run(arms, t, after_s, true);
    EXPECT_EQ(before, after_s < 1.5 ? ArmPhase::moving : ArmPhase::closing);
    ASSERT_TRUE(arms.start(ArmAction::release, t, idle)) << after_s;
    EXPECT_EQ(arms.phase(), ArmPhase::releasing);
    EXPECT_EQ(arms.counters().grasps_aborted, 1u);
    // Open 1.0 s + return 1.5 s = 2.5 s; the box that blocks the hands is never grasped.
    EXPECT_EQ(run(arms, t, 3.0, true), ArmPhase::idle) << after_s;
    EXPECT_FALSE(arms.box_grasped());
    EXPECT_EQ(arms.counters().grasps_succeeded, 0u);
  }
}

TEST(ArmMotion, PresetsReturnToIdle) {
  ArmSequencer arms{ArmMotionConfig{}};
  int64_t t = 0;
  run(arms, t, 2.0, false);
  const Pose idle = {ArmMotionConfig{}.idle, ArmMotionConfig{}.idle};
  ASSERT_TRUE(arms.start(ArmAction::disco, t, idle));
  // Disco: 3 cycles of 1.2 s + 1.5 s return = 5.1 s.
  EXPECT_EQ(run(arms, t, 1.0, false), ArmPhase::preset);
  EXPECT_EQ(run(arms, t, 4.5, false), ArmPhase::idle);
  ASSERT_TRUE(arms.start(ArmAction::clap, t, idle));
  EXPECT_EQ(run(arms, t, 8.0, false), ArmPhase::idle);
  EXPECT_EQ(arms.counters().actions_started, 2u);
}

}  // namespace
}  // namespace fogbot::sim
