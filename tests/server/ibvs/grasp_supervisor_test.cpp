// GraspSupervisor alone: the box-moved check, the grasp time-out, the bounded retries, the back-off
// and the one-off abort. Default config: tolerances 10 px (x) and 7.5 px (size) times box_moved_factor
// 2 = 20 px and 15 px, box_moved_frames 2, grasp_timeout 15 s, max_retries 2, back-off 0.25 m at
// 0.15 m/s.
#include "server/ibvs/grasp_supervisor.hpp"

#include <optional>

#include <gtest/gtest.h>

namespace fogbot::server::ibvs {
namespace {

constexpr int64_t kCommitUs = 5'000'000;
const RobotPose kStill{0, 0, 0, 0.5};

Features sighting(double u, double v, double size, int64_t capture_us) {
  return Features{true, u, v, size, 7, capture_us, std::nullopt};
}

GraspSupervisor committed(PickupConfig config = {}) {
  GraspSupervisor grasp(config, CameraModel{});
  grasp.commit(kCommitUs);
  return grasp;
}

TEST(GraspSupervisor, BoxMovedAfterConsecutiveFramesOutOfTolerance) {
  // 40 px sideways (> 20 px) on two consecutive frames captured after the commit: box moved. One
  // frame back in tolerance in between starts the count again.
  GraspSupervisor grasp = committed();
  grasp.on_sighting(sighting(359.5, 239.5, 192, kCommitUs + 100'000), kStill, kStill);
  EXPECT_EQ(grasp.box_moved_count(), 1);
  EXPECT_EQ(grasp.check(kCommitUs + 100'000), std::nullopt);
  grasp.on_sighting(sighting(339.5, 239.5, 192, kCommitUs + 200'000), kStill, kStill);  // 20 px: in
  EXPECT_EQ(grasp.box_moved_count(), 0);
  grasp.on_sighting(sighting(359.5, 239.5, 192, kCommitUs + 300'000), kStill, kStill);
  grasp.on_sighting(sighting(279.5, 239.5, 192, kCommitUs + 400'000), kStill, kStill);  // -40 px
  EXPECT_EQ(grasp.check(kCommitUs + 400'000), Reason::box_moved);
}

TEST(GraspSupervisor, SizeCountsButTheVerticalDoesNot) {
  // Size 192 + 16 px (> 15 px) counts; 40 px lower (the robot pitching while the arms reach) does not.
  GraspSupervisor grasp = committed();
  grasp.on_sighting(sighting(319.5, 279.5, 192, kCommitUs), kStill, kStill);
  grasp.on_sighting(sighting(319.5, 199.5, 192, kCommitUs + 100'000), kStill, kStill);
  EXPECT_EQ(grasp.box_moved_count(), 0);
  grasp.on_sighting(sighting(319.5, 239.5, 208, kCommitUs + 200'000), kStill, kStill);
  grasp.on_sighting(sighting(319.5, 239.5, 176, kCommitUs + 300'000), kStill, kStill);
  EXPECT_EQ(grasp.check(kCommitUs + 300'000), Reason::box_moved);
}

TEST(GraspSupervisor, FramesCapturedBeforeTheCommitDoNotCount) {
  GraspSupervisor grasp = committed();
  grasp.on_sighting(sighting(359.5, 239.5, 192, kCommitUs - 1), kStill, kStill);
  grasp.on_sighting(sighting(359.5, 239.5, 192, kCommitUs - 1), kStill, kStill);
  EXPECT_EQ(grasp.box_moved_count(), 0);
  grasp.on_sighting(sighting(359.5, 239.5, 192, kCommitUs), kStill, kStill);  // at the commit: counts
  EXPECT_EQ(grasp.box_moved_count(), 1);
}

TEST(GraspSupervisor, MotionStillInFlightIsCompensated) {
  // Captured 0.6 m away (600 * 0.16 / 0.6 = 160 px: 32 px under the target, out) while the robot was
  // still 0.1 m short of where it stands now: seen from now the tag is 0.5 m away, 192 px, in.
  GraspSupervisor grasp = committed();
  const RobotPose capture{0.0, 0, 0, 0.5};
  const RobotPose now{0.1, 0, 0, 0.5};
  grasp.on_sighting(sighting(319.5, 239.5, 160, kCommitUs + 100'000), capture, now);
  EXPECT_EQ(grasp.box_moved_count(), 0);
  grasp.on_sighting(sighting(319.5, 239.5, 160, kCommitUs + 200'000), now, now);
  EXPECT_EQ(grasp.box_moved_count(), 1);
}

TEST(GraspSupervisor, ClosedHandsEndTheCheck) {
  GraspSupervisor grasp = committed();
  grasp.on_sighting(sighting(359.5, 239.5, 192, kCommitUs + 100'000), kStill, kStill);
  grasp.on_hands_closed();
  EXPECT_TRUE(grasp.hands_closed());
  EXPECT_EQ(grasp.box_moved_count(), 0);
  grasp.on_sighting(sighting(359.5, 199.5, 192, kCommitUs + 200'000), kStill, kStill);
  grasp.on_sighting(sighting(359.5, 199.5, 192, kCommitUs + 300'000), kStill, kStill);
  EXPECT_EQ(grasp.check(kCommitUs + 300'000), std::nullopt);
  // The next attempt's hands start open.
  grasp.commit(kCommitUs + 1'000'000);
  EXPECT_FALSE(grasp.hands_closed());
}

TEST(GraspSupervisor, GraspTimesOutAfterGraspTimeout) {
  // No report within 15 s of the commit: grasp_timeout, strictly after 15 s. A moved box comes first.
  GraspSupervisor grasp = committed();
  EXPECT_EQ(grasp.check(kCommitUs + 15'000'000), std::nullopt);
  EXPECT_EQ(grasp.check(kCommitUs + 15'000'001), Reason::grasp_timeout);
  grasp.on_sighting(sighting(359.5, 239.5, 192, kCommitUs + 100'000), kStill, kStill);
  grasp.on_sighting(sighting(359.5, 239.5, 192, kCommitUs + 200'000), kStill, kStill);
  EXPECT_EQ(grasp.check(kCommitUs + 15'000'001), Reason::box_moved);
}

TEST(GraspSupervisor, RetriesAreBoundedAndTheLastFailureAborts) {
  // max_retries 2: two retries are granted, the third failure is final and aborts the grasp once.
  GraspSupervisor grasp = committed();
  EXPECT_TRUE(grasp.retry(kCommitUs, kStill));
  EXPECT_TRUE(grasp.retry(kCommitUs, kStill));
  EXPECT_EQ(grasp.retries(), 2);
  EXPECT_FALSE(grasp.take_abort());
  EXPECT_FALSE(grasp.retry(kCommitUs, kStill));
  EXPECT_EQ(grasp.retries(), 2);
  EXPECT_TRUE(grasp.take_abort());
  EXPECT_FALSE(grasp.take_abort());
  grasp.restart();
  EXPECT_EQ(grasp.retries(), 0);
  // max_retries 0: the first failure is final.
  PickupConfig none;
  none.max_retries = 0;
  GraspSupervisor once = committed(none);
  EXPECT_FALSE(once.retry(kCommitUs, kStill));
}

TEST(GraspSupervisor, BackOffReversesByOdometry) {
  // Reverse at 0.15 m/s with abort_grasp; the deciding step (at the retry's time) is the first step.
  // 0.25 m reversed by odometry ends it with a zero command.
  GraspSupervisor grasp = committed();
  ASSERT_TRUE(grasp.retry(kCommitUs, RobotPose{1.0, 0, 0, 0.5}));
  GraspSupervisor::BackOffStep step = grasp.back_off(kCommitUs, RobotPose{1.0, 0, 0, 0.5}, 0);
  EXPECT_FALSE(step.finished);
  EXPECT_TRUE(step.first_step);
  EXPECT_FLOAT_EQ(step.command.linear_mps, -0.15f);
  EXPECT_TRUE(step.command.abort_grasp);
  step = grasp.back_off(kCommitUs + 200'000, RobotPose{0.76, 0, 0, 0.5}, 0);  // 0.24 m
  EXPECT_FALSE(step.finished);
  EXPECT_FALSE(step.first_step);
  step = grasp.back_off(kCommitUs + 400'000, RobotPose{0.75, 0, 0, 0.5}, 0);  // 0.25 m
  EXPECT_TRUE(step.finished);
  EXPECT_EQ(step.command.linear_mps, 0.0f);
  EXPECT_FALSE(step.command.abort_grasp);
}

TEST(GraspSupervisor, BackOffIsBoundedInTime) {
  // Odometry stuck: 2 * 0.25 / 0.15 s = 3.333333 s (3'333'333 us) + round trip 0.2 s + 1 s of slack
  // = 4'533'333 us after the retry.
  GraspSupervisor grasp = committed();
  ASSERT_TRUE(grasp.retry(kCommitUs, kStill));
  EXPECT_FALSE(grasp.back_off(kCommitUs + 4'533'332, kStill, 200'000).finished);
  EXPECT_TRUE(grasp.back_off(kCommitUs + 4'533'333, kStill, 200'000).finished);
}

TEST(GraspSupervisor, RequestedAbortIsTakenOnce) {
  GraspSupervisor grasp(PickupConfig{}, CameraModel{});
  EXPECT_FALSE(grasp.take_abort());
  grasp.request_abort();
  EXPECT_TRUE(grasp.take_abort());
  EXPECT_FALSE(grasp.take_abort());
}

}  // namespace
}  // namespace fogbot::server::ibvs
