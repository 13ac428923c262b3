// TargetEstimator alone: odometry compensation to the newest odometry instant, the tracker's
// prediction and feed-forward, the fall-backs to the raw sighting, the delay, the predicted side.
#include "server/ibvs/target_estimator.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace fogbot::server::ibvs {
namespace {

const CameraModel kCamera{};

// What the camera at `pose` sees of a tag centred at `world` (odometry frame), captured at t_us.
Features seen_from(const RobotPose& pose, const Eigen::Vector3d& world, int64_t t_us) {
  const Features like{true, 0, 0, 0, 7, t_us, std::nullopt};
  return features_from_camera_point(camera_from_world(pose, world), kCamera, 0.16, like);
}

// A tag moving at `velocity` (m/s, odometry frame) from `start`, seen every 100 ms for 2 s by a robot
// standing at the origin (telemetry with every frame); returns the time of the last sighting.
int64_t track(TargetEstimator& estimator, const Eigen::Vector3d& start, const Eigen::Vector3d& velocity) {
  const RobotPose origin{0, 0, 0, 0.5};
  int64_t t_us = 0;
  for (int k = 0; k <= 20; ++k) {
    t_us = 100'000 * k;
    estimator.add_motion(RobotMotion{t_us, 0, 0, 0, 0.5});
    RobotPose pose;
    estimator.add_sighting(seen_from(origin, start + velocity * (static_cast<double>(t_us) * 1e-6), t_us),
                           pose);
  }
  return t_us;
}

TEST(TargetEstimator, NoSightingIsNoEstimate) {
  TargetEstimator estimator(PickupConfig{}, kCamera);
  EXPECT_FALSE(estimator.has_sighting());
  EXPECT_FALSE(estimator.estimate(0).valid);
  EXPECT_EQ(estimator.target_speed_mps(), 0.0);
  EXPECT_FALSE(estimator.target_moving());
  EXPECT_FALSE(estimator.target_slow());
  EXPECT_EQ(estimator.predicted_side(0), 0.0);
}

TEST(TargetEstimator, OdometryBringsTheSightingToTheNewestOdometryInstant) {
  // A tag on the axis at 2 m (48 px) captured at 0.5 s with the robot at x = 0; odometry at 0.9 s says
  // x = 1 m. Seen from there the tag is 1 m away: 600 * 0.16 / 1 = 96 px, still on the axis. The
  // estimate stands for 0.9 s, the newest odometry instant, whatever now is.
  TargetEstimator estimator(PickupConfig{}, kCamera);
  ASSERT_TRUE(estimator.add_motion(RobotMotion{500'000, 0.0, 0, 0, 0.5}));
  ASSERT_TRUE(estimator.add_motion(RobotMotion{900'000, 1.0, 0, 0, 0.5}));
  RobotPose capture_pose;
  EXPECT_EQ(estimator.add_sighting(Features{true, 319.5, 239.5, 48.0, 7, 500'000, std::nullopt}, capture_pose),
            PoseLookup::interpolated);
  EXPECT_DOUBLE_EQ(capture_pose.x_m, 0.0);
  const TargetEstimate estimate = estimator.estimate(1'000'000);
  ASSERT_TRUE(estimate.valid);
  EXPECT_NEAR(estimate.features.size_px, 96.0, 1e-9);
  EXPECT_NEAR(estimate.features.centre_x_px, 319.5, 1e-9);
  EXPECT_NEAR(estimate.features.centre_y_px, 239.5, 1e-9);
  EXPECT_EQ(estimate.reference_us, 900'000);
  EXPECT_EQ(estimate.features.capture_us, 500'000);  // kept from the sighting
  EXPECT_TRUE(estimate.target_velocity_camera.isZero());
}

TEST(TargetEstimator, RawSightingWithoutPredictionOrWithStaleOdometry) {
  // Odometry at 0 (x = 0) and 0.1 s (x = 0.5 m); a 48 px tag (2 m) captured at 0. Compensated: 1.5 m,
  // 600 * 0.16 / 1.5 = 64 px at 0.1 s. Odometry is fresh up to frame_timeout_us (1.5 s) after its
  // newest sample, inclusive; beyond, and with predict off, the estimate is the raw 48 px at 0.
  PickupConfig predicting;
  PickupConfig raw;
  raw.predict = false;
  for (const PickupConfig& config : {predicting, raw}) {
    TargetEstimator estimator(config, kCamera);
    estimator.add_motion(RobotMotion{0, 0.0, 0, 0, 0.5});
    estimator.add_motion(RobotMotion{100'000, 0.5, 0, 0, 0.5});
    RobotPose pose;
    estimator.add_sighting(Features{true, 319.5, 239.5, 48.0, 7, 0, std::nullopt}, pose);
    const TargetEstimate fresh = estimator.estimate(1'600'000);
    const TargetEstimate stale = estimator.estimate(1'600'001);
    ASSERT_TRUE(fresh.valid && stale.valid);
    if (config.predict) {
      EXPECT_NEAR(fresh.features.size_px, 64.0, 1e-9);
      EXPECT_EQ(fresh.reference_us, 100'000);
    } else {
      EXPECT_DOUBLE_EQ(fresh.features.size_px, 48.0);
      EXPECT_EQ(fresh.reference_us, 0);
    }
    EXPECT_DOUBLE_EQ(stale.features.size_px, 48.0);
    EXPECT_EQ(stale.reference_us, 0);
  }
}

TEST(TargetEstimator, MovingTargetIsPredictedAndFedForward) {
  // A tag 2 m ahead, 0.1 m left, walking left at 0.2 m/s, seen exactly every 100 ms for 2 s. The
  // newest odometry comes 300 ms after the last sighting: the estimate stands for that instant, so
  // the tag is 0.1 + 0.2 * 2.3 = 0.56 m left, u = 319.5 - 600 * 0.56 / 2 = 151.5 px. Its velocity in
  // the camera frame is (-0.2, 0, 0) (camera x points right), fed forward; it is moving, not slow,
  // and predicted on the left (+1).
  TargetEstimator estimator(PickupConfig{}, kCamera);
  const int64_t last_us = track(estimator, {2.0, 0.1, 0.5}, {0.0, 0.2, 0.0});
  estimator.add_motion(RobotMotion{last_us + 300'000, 0, 0, 0, 0.5});
  const TargetEstimate estimate = estimator.estimate(last_us + 400'000);
  ASSERT_TRUE(estimate.valid);
  EXPECT_EQ(estimate.reference_us, last_us + 300'000);
  EXPECT_NEAR(estimate.features.centre_x_px, 151.5, 0.5);
  EXPECT_NEAR(estimate.features.size_px, 48.0, 0.1);
  EXPECT_NEAR(estimate.target_velocity_camera.x(), -0.2, 0.005);
  EXPECT_NEAR(estimate.target_velocity_camera.y(), 0.0, 0.005);
  EXPECT_NEAR(estimate.target_velocity_camera.z(), 0.0, 0.005);
  EXPECT_TRUE(estimator.target_moving());
  EXPECT_FALSE(estimator.target_slow());
  EXPECT_NEAR(estimator.target_speed_mps(), 0.2, 0.005);
  EXPECT_EQ(estimator.predicted_side(last_us + 400'000), 1.0);
}

TEST(TargetEstimator, FeedForwardIsClampedAndCanBeSwitchedOff) {
  // The same walk at 0.2 m/s: with max_target_speed_estimate_mps 0.1 the fed-forward velocity is
  // scaled to 0.1 m/s; with feed_forward off it is zero (the position is still predicted).
  PickupConfig clamped;
  clamped.max_target_speed_estimate_mps = 0.1;
  TargetEstimator a(clamped, kCamera);
  track(a, {2.0, 0.1, 0.5}, {0.0, 0.2, 0.0});
  EXPECT_NEAR(a.estimate(2'100'000).target_velocity_camera.norm(), 0.1, 1e-12);

  PickupConfig off;
  off.feed_forward = false;
  TargetEstimator b(off, kCamera);
  track(b, {2.0, 0.1, 0.5}, {0.0, 0.2, 0.0});
  EXPECT_TRUE(b.estimate(2'100'000).target_velocity_camera.isZero());
  EXPECT_TRUE(b.target_moving());
}

TEST(TargetEstimator, SlowTargetIsNotExtrapolated) {
  // 0.02 m/s is under max_target_speed_mps (0.05): the tag is taken as static at the tracker's last
  // update (0.1 + 0.02 * 2 = 0.14 m left: u = 319.5 - 600 * 0.14 / 2 = 277.5 px), even 1 s later,
  // and nothing is fed forward. It is slow enough to commit to, and no side is predicted.
  TargetEstimator estimator(PickupConfig{}, kCamera);
  const int64_t last_us = track(estimator, {2.0, 0.1, 0.5}, {0.0, 0.02, 0.0});
  estimator.add_motion(RobotMotion{last_us + 1'000'000, 0, 0, 0, 0.5});
  const TargetEstimate estimate = estimator.estimate(last_us + 1'000'000);
  ASSERT_TRUE(estimate.valid);
  EXPECT_NEAR(estimate.features.centre_x_px, 277.5, 0.3);
  EXPECT_TRUE(estimate.target_velocity_camera.isZero());
  EXPECT_FALSE(estimator.target_moving());
  EXPECT_TRUE(estimator.target_slow());
  EXPECT_EQ(estimator.predicted_side(last_us + 1'000'000), 0.0);
}

TEST(TargetEstimator, PredictedSideOfAMovingTarget) {
  // Walking right at 0.2 m/s from straight ahead: predicted on the right (-1) once it is more than a
  // tolerance (10 px = 10 * 2 / 600 = 3.3 cm at 2 m) off centre; the prediction runs at most coast +
  // frame time-out (2.1 s) past the last update. Without prediction there is no side.
  TargetEstimator estimator(PickupConfig{}, kCamera);
  const int64_t last_us = track(estimator, {2.0, -0.4, 0.5}, {0.0, -0.2, 0.0});
  EXPECT_EQ(estimator.predicted_side(last_us), -1.0);
  EXPECT_EQ(estimator.predicted_side(last_us + 60'000'000), -1.0);  // held at 2.1 s: 1.22 m right

  // Walking left from 0.8 m right: at the last update it is 0.8 - 0.2 * 2 = 0.4 m right; 2.1 s later
  // 0.02 m left, within the tolerance: straight ahead, 0; any later the prediction is held there.
  TargetEstimator crossing(PickupConfig{}, kCamera);
  const int64_t crossed_us = track(crossing, {2.0, -0.8, 0.5}, {0.0, 0.2, 0.0});
  EXPECT_EQ(crossing.predicted_side(crossed_us), -1.0);
  EXPECT_EQ(crossing.predicted_side(crossed_us + 2'100'000), 0.0);
  EXPECT_EQ(crossing.predicted_side(crossed_us + 60'000'000), 0.0);

  PickupConfig raw;
  raw.predict = false;
  TargetEstimator off(raw, kCamera);
  const int64_t off_us = track(off, {2.0, -0.4, 0.5}, {0.0, -0.2, 0.0});
  EXPECT_EQ(off.predicted_side(off_us), 0.0);
}

TEST(TargetEstimator, DelayIsTheAgePlusHalfTheRoundTripPlusTheRobotResponse) {
  // now 1.0 s, reference 0.8 s, round trip 200 ms, robot response 150 ms (default):
  // 0.2 + 0.1 + 0.15 = 0.45 s. A reference after now counts as age 0: 0.1 + 0.15 = 0.25 s.
  const TargetEstimator estimator(PickupConfig{}, kCamera);
  EXPECT_NEAR(estimator.delay_s(1'000'000, 800'000, 200'000), 0.45, 1e-12);
  EXPECT_NEAR(estimator.delay_s(1'000'000, 1'200'000, 200'000), 0.25, 1e-12);
}

TEST(TargetEstimator, TagBehindTheCameraIsNoEstimate) {
  // A 96 px tag (1 m) captured at x = 0; odometry says the robot is now 2 m further: the tag would be
  // 1 m behind the camera.
  TargetEstimator estimator(PickupConfig{}, kCamera);
  estimator.add_motion(RobotMotion{0, 0.0, 0, 0, 0.5});
  estimator.add_motion(RobotMotion{500'000, 2.0, 0, 0, 0.5});
  RobotPose pose;
  estimator.add_sighting(Features{true, 319.5, 239.5, 96.0, 7, 0, std::nullopt}, pose);
  EXPECT_TRUE(estimator.has_sighting());
  EXPECT_FALSE(estimator.estimate(500'000).valid);
}

TEST(TargetEstimator, TrackerRestartsAfterAGapOfTwiceTheCoast) {
  // Three sightings 100 ms apart: the tracker has a velocity (3 updates) and the tag is slow. A fourth
  // 1.3 s later (over 2 * coast_us = 1.2 s) restarts the tracker: one update, not yet "slow".
  TargetEstimator estimator(PickupConfig{}, kCamera);
  RobotPose pose;
  for (int64_t t : {0, 100'000, 200'000}) {
    estimator.add_motion(RobotMotion{t, 0, 0, 0, 0.5});
    estimator.add_sighting(Features{true, 319.5, 239.5, 96.0, 7, t, std::nullopt}, pose);
  }
  EXPECT_TRUE(estimator.target_slow());
  estimator.add_sighting(Features{true, 319.5, 239.5, 96.0, 7, 1'500'000, std::nullopt}, pose);
  EXPECT_FALSE(estimator.target_slow());
}

TEST(TargetEstimator, CapturePoseLookupAndRefusedOdometry) {
  // Without odometry the lookup is empty (the origin); a capture after the newest sample is clamped to
  // it, one before the oldest to that. Odometry out of order or not finite is refused.
  TargetEstimator estimator(PickupConfig{}, kCamera);
  RobotPose pose;
  EXPECT_EQ(estimator.add_sighting(Features{true, 319.5, 239.5, 96.0, 7, 0, std::nullopt}, pose), PoseLookup::empty);
  estimator.add_motion(RobotMotion{100'000, 0.1, 0, 0, 0.5});
  estimator.add_motion(RobotMotion{200'000, 0.2, 0, 0, 0.5});
  EXPECT_FALSE(estimator.add_motion(RobotMotion{150'000, 0.3, 0, 0, 0.5}));
  EXPECT_FALSE(estimator.add_motion(RobotMotion{300'000, std::nan(""), 0, 0, 0.5}));
  EXPECT_EQ(estimator.add_sighting(Features{true, 319.5, 239.5, 96.0, 7, 250'000, std::nullopt}, pose),
            PoseLookup::clamped_new);
  EXPECT_DOUBLE_EQ(pose.x_m, 0.2);
  TargetEstimator early(PickupConfig{}, kCamera);
  early.add_motion(RobotMotion{100'000, 0.1, 0, 0, 0.5});
  EXPECT_EQ(early.add_sighting(Features{true, 319.5, 239.5, 96.0, 7, 50'000, std::nullopt}, pose),
            PoseLookup::clamped_old);
  EXPECT_DOUBLE_EQ(pose.x_m, 0.1);
}

TEST(TargetEstimator, ForgetTargetKeepsTheOdometry) {
  TargetEstimator estimator(PickupConfig{}, kCamera);
  estimator.add_motion(RobotMotion{100'000, 0.7, 0, 0, 0.5});
  RobotPose pose;
  estimator.add_sighting(Features{true, 319.5, 239.5, 96.0, 7, 100'000, std::nullopt}, pose);
  estimator.forget_target();
  EXPECT_FALSE(estimator.has_sighting());
  EXPECT_FALSE(estimator.estimate(100'000).valid);
  EXPECT_DOUBLE_EQ(estimator.newest_pose().x_m, 0.7);
}

}  // namespace
}  // namespace fogbot::server::ibvs

namespace fogbot::server::ibvs {
namespace {

TEST(TargetEstimatorPlace, TheTagsPlaceAndNormalInOdometryAreKeptAcrossATrackerReset) {
  // The robot at (1, 2) heading pi/2 sees the tag straight ahead at 2 m (48 px, centred): the tag
  // stands at (1, 4). Its line of sight back to the camera points -y (heading -pi/2). Without a
  // corner angle the normal is that line of sight; then a sighting 0.3 rad off the normal (the camera
  // to the right of it) measures -pi/2 - 0.3, which replaces the guess; a second at 0.4 rad
  // (-pi/2 - 0.4) moves the kept normal 0.3 of the way: -pi/2 - 0.33.
  TargetEstimator estimator(PickupConfig{}, CameraModel{});
  EXPECT_FALSE(estimator.tag_place().has_value());
  RobotPose pose;
  ASSERT_TRUE(estimator.add_motion(RobotMotion{0, 1, 2, std::numbers::pi / 2, 0.5}));
  estimator.add_sighting(Features{true, 319.5, 239.5, 48.0, 7, 0, std::nullopt}, pose);
  ASSERT_TRUE(estimator.tag_place().has_value());
  EXPECT_NEAR(estimator.tag_place()->x_m, 1.0, 1e-9);
  EXPECT_NEAR(estimator.tag_place()->y_m, 4.0, 1e-9);
  EXPECT_NEAR(estimator.tag_place()->normal_rad, -std::numbers::pi / 2, 1e-9);
  EXPECT_FALSE(estimator.tag_place()->normal_measured);
  EXPECT_FALSE(estimator.tag_place()->moving);
  estimator.add_sighting(Features{true, 319.5, 239.5, 48.0, 7, 100'000, 0.3}, pose);
  EXPECT_NEAR(estimator.tag_place()->normal_rad, -std::numbers::pi / 2 - 0.3, 1e-9);
  EXPECT_TRUE(estimator.tag_place()->normal_measured);
  estimator.add_sighting(Features{true, 319.5, 239.5, 48.0, 7, 200'000, 0.4}, pose);
  EXPECT_NEAR(estimator.tag_place()->normal_rad, -std::numbers::pi / 2 - 0.33, 1e-9);
  // An angle of 0 (the corners gave a side but no magnitude) leaves the normal as it was.
  estimator.add_sighting(Features{true, 319.5, 239.5, 48.0, 7, 300'000, -0.0}, pose);
  EXPECT_NEAR(estimator.tag_place()->normal_rad, -std::numbers::pi / 2 - 0.33, 1e-9);
  // Losing the tag resets the tracker, not the place; a restart (forget_target) forgets it.
  estimator.reset_tracker();
  ASSERT_TRUE(estimator.tag_place().has_value());
  EXPECT_NEAR(estimator.tag_place()->y_m, 4.0, 1e-9);
  // The snapshot carries it.
  TargetEstimator copy(PickupConfig{}, CameraModel{});
  copy.restore(estimator.state());
  ASSERT_TRUE(copy.tag_place().has_value());
  EXPECT_EQ(copy.tag_place()->normal_rad, estimator.tag_place()->normal_rad);
  estimator.forget_target();
  EXPECT_FALSE(estimator.tag_place().has_value());
}

TEST(TargetEstimatorPlace, TheKeptNormalAveragesAcrossTheAngleWrap) {
  // The robot at the origin heading 0 sees the tag 2 m ahead at (2, 0); the line of sight back is pi.
  // A sighting -0.1 rad off the normal measures pi + 0.1, wrapped to -pi + 0.1; one at +0.1 measures
  // pi - 0.1. Blended across the wrap: -pi + 0.1 + 0.3 * wrap(pi - 0.1 - (-pi + 0.1)) = -pi + 0.1
  // + 0.3 * (-0.2) = -pi + 0.04, not a value near 0.
  TargetEstimator estimator(PickupConfig{}, CameraModel{});
  RobotPose pose;
  ASSERT_TRUE(estimator.add_motion(RobotMotion{0, 0, 0, 0, 0.5}));
  estimator.add_sighting(Features{true, 319.5, 239.5, 48.0, 7, 0, -0.1}, pose);
  EXPECT_NEAR(estimator.tag_place()->normal_rad, -std::numbers::pi + 0.1, 1e-9);
  estimator.add_sighting(Features{true, 319.5, 239.5, 48.0, 7, 100'000, 0.1}, pose);
  EXPECT_NEAR(estimator.tag_place()->normal_rad, -std::numbers::pi + 0.04, 1e-9);
}

}  // namespace
}  // namespace fogbot::server::ibvs
