#include "server/ibvs/pickup_controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace fogbot::server::ibvs {
namespace {

constexpr int64_t kPeriodUs = 200'000;  // 5 Hz

// A controller with a static robot: telemetry says "at the origin" at every step, frames come with a
// fixed latency. Pixel coordinates are given directly.
struct Rig {
  explicit Rig(PickupConfig config = PickupConfig{}) : controller(config, CameraModel{}) {
    controller.set_round_trip_us(0);
  }
  void start() { controller.start(now); }
  void frame(double u, double v, double size, int64_t latency_us = 100'000, bool visible = true,
             int id = 7) {
    controller.on_features(Features{visible, u, v, size, id, now - latency_us});
  }
  PickupCommand step() {
    controller.on_robot_motion(RobotMotion{now, odom_x, 0, odom_heading, 0.5});
    const PickupCommand c = controller.step(now);
    now += kPeriodUs;
    return c;
  }
  // One period: a frame at (u, v, size) captured 100 ms ago, then a step.
  PickupCommand tick(double u, double v, double size) {
    frame(u, v, size);
    return step();
  }
  PickupController controller;
  int64_t now = 1'000'000;
  double odom_x = 0;
  double odom_heading = 0;
};

PickupConfig plain_config() {
  // The law alone: no prediction, no scheduling, no robot lag, lambda 1 per second.
  PickupConfig c;
  c.predict = false;
  c.schedule_gain = false;
  c.robot_response_us = 0;
  c.lambda_per_s = 1.0;
  return c;
}

bool is_zero(const PickupCommand& c) {
  return c.linear_mps == 0 && c.yaw_rate_radps == 0 && c.height_rate_mps == 0;
}

TEST(PickupConfig, BadConfigThrowsWithTheFieldName) {
  auto expect_bad = [](auto mutate, const std::string& field) {
    PickupConfig c;
    mutate(c);
    try {
      PickupController controller(c, CameraModel{});
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_bad([](PickupConfig& c) { c.tag_size_m = 0; }, "tag_size_m");
  expect_bad([](PickupConfig& c) { c.target_size_px = 500; }, "target_size_px");
  expect_bad([](PickupConfig& c) { c.target_x_px = 640; }, "target_x_px");
  expect_bad([](PickupConfig& c) { c.tolerance_y_px = -1; }, "tolerances");
  expect_bad([](PickupConfig& c) { c.lambda_per_s = std::nan(""); }, "lambda_per_s");
  expect_bad([](PickupConfig& c) { c.lambda_per_s = 11; }, "lambda_per_s / rate_hz");  // 11/5 > 2
  expect_bad([](PickupConfig& c) { c.rate_hz = 0; }, "rate_hz");
  expect_bad([](PickupConfig& c) { c.coast_us = -1; }, "coast_us");
  expect_bad([](PickupConfig& c) { c.max_linear_mps = 0; }, "speed limits");
  expect_bad([](PickupConfig& c) { c.dwell_steps = 0; }, "dwell_steps");
  expect_bad([](PickupConfig& c) { c.max_retries = -1; }, "max_retries");
  expect_bad([](PickupConfig& c) { c.backoff_speed_mps = 1.0; }, "backoff_speed_mps");
  expect_bad([](PickupConfig& c) { c.box_moved_factor = 0.5; }, "box_moved_factor");
  expect_bad([](PickupConfig& c) { c.target_tag_id = -2; }, "target_tag_id");
  expect_bad([](PickupConfig& c) { c.search_yaw_rate_radps = -1.0; }, "search_yaw_rate_radps");
  expect_bad([](PickupConfig& c) { c.search_too_close_factor = 0.0; }, "search_too_close_factor");
  expect_bad([](PickupConfig& c) { c.search_reverse_speed_mps = 0; }, "search_reverse_speed_mps");
  CameraModel camera;
  camera.fx_px = -1;
  EXPECT_THROW(PickupController(PickupConfig{}, camera), std::invalid_argument);
  EXPECT_NO_THROW(PickupController(PickupConfig{}, CameraModel{}));
}

TEST(PickupController, IdleUntilStartedAndZeroWhileWaiting) {
  Rig rig;
  EXPECT_TRUE(is_zero(rig.tick(379.5, 239.5, 96)));  // not started: frames are ignored
  EXPECT_EQ(rig.controller.status().phase, Phase::idle);
  EXPECT_STREQ(to_string(Phase::idle), "idle");
  rig.start();
  EXPECT_TRUE(is_zero(rig.step()));  // started, no frame yet
  EXPECT_EQ(rig.controller.status().phase, Phase::approach);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::waiting_for_tag);
}

TEST(PickupController, Phase1VelocityByHandAndSaturation) {
  // x = 60/600 = 0.1, size 96 px -> Z = 1 m, Z* = 0.5 m, lambda 1: the hand computation of
  // ServoVelocity.Phase1ByHand gives forward 0.515 m/s, yaw -0.15 rad/s. With max_linear 1 it passes;
  // with the default 0.4 m/s it saturates to 0.4 and the yaw is unchanged. No edge is near (margins
  // 211 and 191 px > 80 px), so neither the slow-down nor the height assist acts.
  PickupConfig c = plain_config();
  c.max_linear_mps = 1.0;
  Rig wide(c);
  wide.start();
  const PickupCommand free = wide.tick(379.5, 239.5, 96);
  EXPECT_NEAR(free.linear_mps, 0.515, 1e-5);
  EXPECT_NEAR(free.yaw_rate_radps, -0.15, 1e-5);
  EXPECT_EQ(free.height_rate_mps, 0.0f);
  EXPECT_DOUBLE_EQ(wide.controller.status().lambda_used, 1.0);

  Rig limited(plain_config());
  limited.start();
  const PickupCommand sat = limited.tick(379.5, 239.5, 96);
  EXPECT_FLOAT_EQ(sat.linear_mps, 0.4f);
  EXPECT_NEAR(sat.yaw_rate_radps, -0.15, 1e-5);
}

TEST(PickupController, YawAndHeightRatesSaturate) {
  // A tag at the far left (x = -300/600 = -0.5) at Z* and 100 px low: the raw law asks for more than
  // 0.8 rad/s of left turn (w_y ~ -lambda x / (1 + x^2) * ... with lambda 1.9) and more than 0.1 m/s of
  // height in phase 2; both are clamped.
  PickupConfig c = plain_config();
  c.lambda_per_s = 1.9;
  c.max_yaw_rate_radps = 0.1;
  c.max_height_rate_mps = 0.01;
  Rig rig(c);
  rig.start();
  const PickupCommand cmd = rig.tick(19.5 + 96, 239.5, 192);
  EXPECT_FLOAT_EQ(cmd.yaw_rate_radps, 0.1f);  // tag to the left: turn left (positive), clamped
  // On the centre line with the right size, 100 px below: phase 2, lowering, clamped to -0.01 m/s.
  Rig rig2(c);
  rig2.start();
  const PickupCommand down = rig2.tick(319.5, 339.5, 192);
  EXPECT_EQ(rig2.controller.status().phase, Phase::align_height);
  EXPECT_FLOAT_EQ(down.height_rate_mps, -0.01f);
}

TEST(PickupController, SlowsDownNearTheImageEdge) {
  // A 48 px tag at u = 600: its box ends at 624, 15 px from the right edge (639): forward speed is
  // scaled by 15/40 = 0.375 relative to the same step with the slow-down disabled.
  PickupConfig with = plain_config();
  with.max_linear_mps = 5.0;
  PickupConfig without = with;
  without.edge_margin_px = 0;
  Rig a(with), b(without);
  a.start();
  b.start();
  const float slowed = a.tick(600, 239.5, 48).linear_mps;
  const float full = b.tick(600, 239.5, 48).linear_mps;
  ASSERT_GT(full, 0.1f);
  EXPECT_NEAR(slowed / full, 0.375, 1e-4);
}

TEST(PickupController, PhasesApproachAlignCommitDone) {
  Rig rig(plain_config());
  rig.start();
  // Far and centred: phase 1, driving forward.
  EXPECT_GT(rig.tick(319.5, 239.5, 96).linear_mps, 0.0f);
  EXPECT_EQ(rig.controller.status().phase, Phase::approach);
  // The robot drove 0.5 m (odometry, reported before the next capture): on the centre line with the
  // target size but 50 px low: phase 2, lowering (height rate < 0).
  rig.odom_x = 0.5;
  rig.step();
  EXPECT_LT(rig.tick(319.5, 289.5, 192).height_rate_mps, 0.0f);
  EXPECT_EQ(rig.controller.status().phase, Phase::align_height);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::aligning_height);
  // Within tolerance (3 px, 4 px, 2 px): dwell 1, 2, then commit on the third step (dwell_steps 3).
  rig.tick(322.5, 243.5, 194);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::dwelling);
  rig.tick(322.5, 243.5, 194);
  const PickupCommand commit = rig.tick(322.5, 243.5, 194);
  EXPECT_TRUE(commit.grasp);
  EXPECT_TRUE(is_zero(commit));
  EXPECT_EQ(rig.controller.status().phase, Phase::grasp);
  // Level-triggered while waiting for the report.
  EXPECT_TRUE(rig.tick(322.5, 243.5, 194).grasp);
  rig.controller.on_grasp_result(true, rig.now);
  EXPECT_EQ(rig.controller.status().phase, Phase::done);
  const PickupCommand after = rig.step();
  EXPECT_FALSE(after.grasp);
  EXPECT_TRUE(is_zero(after));
  EXPECT_STREQ(rig.controller.status().reason, "grasp succeeded");
}

TEST(PickupController, LeavingToleranceResetsTheDwellAndFallsBack) {
  Rig rig(plain_config());
  rig.start();
  rig.tick(319.5, 239.5, 192);  // straight into phase 2
  rig.tick(319.5, 239.5, 192);  // dwell 1 (phase 2 step in tolerance)
  rig.tick(319.5, 239.5, 192);  // dwell 2
  rig.tick(319.5, 260.5, 192);  // 21 px low: out of tolerance, dwell back to 0
  EXPECT_EQ(rig.controller.status().phase, Phase::align_height);
  rig.tick(319.5, 239.5, 192);  // dwell 1
  EXPECT_EQ(rig.controller.status().phase, Phase::align_height);
  // Size error 40 px > 3 * 7.5: back to phase 1.
  rig.tick(319.5, 239.5, 152);
  EXPECT_EQ(rig.controller.status().phase, Phase::approach);
}

TEST(PickupController, GainIsScheduledAgainstTheRoundTrip) {
  // Frames 100 ms old, robot response 0, nominal 1.25 at T = 0.2 s. delay = 0.1 + rtt/2:
  //   rtt 200 ms -> 0.2 s -> d = 1 -> 0.25 / 0.2 = 1.25 (the nominal);
  //   rtt 600 ms -> 0.4 s -> d = 2 -> (4/27) / 0.2 = 0.741;
  //   rtt 1 s    -> 0.6 s -> d = 3 -> (27/256) / 0.2 = 0.527.
  // Without scheduling it stays 1.25.
  for (bool schedule : {true, false}) {
    PickupConfig c = plain_config();
    c.lambda_per_s = 1.25;
    c.schedule_gain = schedule;
    Rig rig(c);
    rig.start();
    const double expected[] = {1.25, 0.7407, 0.5273};
    const int64_t rtts[] = {200'000, 600'000, 1'000'000};
    for (int i = 0; i < 3; ++i) {
      rig.controller.set_round_trip_us(rtts[i]);
      rig.tick(319.5, 239.5, 96);
      EXPECT_NEAR(rig.controller.status().lambda_used, schedule ? expected[i] : 1.25, 1e-4);
      EXPECT_NEAR(rig.controller.status().delay_s, 0.1 + static_cast<double>(rtts[i]) * 0.5e-6, 1e-9);
    }
  }
}

TEST(PickupController, PredictionRemovesTheLagOfAMovingTarget) {
  // A tag 2 m ahead moving right at 0.1 m/s: 600 * 0.1 / 2 = 30 px/s in the image. Frames at 10 Hz
  // arrive 400 ms after capture, so the newest frame lags the truth by 30 * 0.4 = 12 px. With
  // prediction the estimate at the newest odometry time (now) must be within 2 px of the truth; without
  // it the estimate is the 12 px stale frame.
  for (bool predict : {true, false}) {
    PickupConfig c;
    c.predict = predict;
    c.feed_forward = false;
    Rig rig(c);
    rig.start();
    const int64_t latency = 400'000;
    const auto truth_u = [&](int64_t t) { return 229.5 + 30.0 * static_cast<double>(t - 1'000'000) * 1e-6; };
    for (int k = 0; k < 30; ++k) {
      // Two frames per 5 Hz period.
      for (int64_t offset : {int64_t{100'000}, int64_t{0}}) {
        const int64_t capture = rig.now - latency - offset;
        if (capture >= 1'000'000) {
          rig.controller.on_features(Features{true, truth_u(capture), 239.5, 48.0, 7, capture});
        }
      }
      rig.step();
    }
    const int64_t last_step = rig.now - kPeriodUs;
    const double error = rig.controller.status().centre_x_px - truth_u(last_step);
    if (predict) {
      EXPECT_NEAR(error, 0.0, 2.0);
    } else {
      EXPECT_NEAR(error, -12.0, 0.5);
    }
  }
}

TEST(PickupController, OdometryBringsTheFrameToNow) {
  // Tag on the axis at 2 m (48 px) in a frame captured 400 ms ago; since then the robot drove 1 m
  // forward (odometry at capture: x = 0, now: x = 1). The compensated estimate is 96 px (Z = 1 m).
  PickupConfig c;
  c.feed_forward = false;
  PickupController controller(c, CameraModel{});
  controller.start(0);
  controller.on_robot_motion(RobotMotion{500'000, 0.0, 0, 0, 0.5});
  controller.on_robot_motion(RobotMotion{900'000, 1.0, 0, 0, 0.5});
  controller.on_features(Features{true, 319.5, 239.5, 48.0, 7, 500'000});
  controller.step(900'000);
  EXPECT_NEAR(controller.status().size_px, 96.0, 1e-6);
  EXPECT_EQ(controller.counters().pose_not_covered, 0u);
}

TEST(PickupController, WithoutOdometryTheRawDetectionIsUsed) {
  // No telemetry at all: the tag's apparent approach (48 px, then 60 px, then 72 px: the robot driving)
  // must not be taken for target motion and fed forward; the estimate is the newest raw frame, 72 px.
  PickupConfig c;
  PickupController controller(c, CameraModel{});
  controller.start(0);
  const double sizes[] = {48, 60, 72};
  for (int k = 0; k < 3; ++k) {
    const int64_t now = 200'000 * (k + 1);
    controller.on_features(Features{true, 319.5, 239.5, sizes[k], 7, now - 100'000});
    controller.step(now);
  }
  EXPECT_DOUBLE_EQ(controller.status().size_px, 72.0);
  EXPECT_NEAR(controller.status().delay_s, 0.1 + 0.1 + 0.15, 1e-9);  // raw age + rtt/2 + response
}

TEST(PickupController, LostTagCoastsThenStopsThenResumes) {
  // coast 600 ms: after the last sighting, frames without the tag keep the servo going on the
  // prediction ("coasting") until a frame more than 600 ms newer than the sighting; then zero command,
  // "lost, waiting". The tag reappearing resumes phase 1.
  PickupConfig c;
  c.coast_us = 600'000;
  Rig rig(c);
  rig.start();
  for (int k = 0; k < 5; ++k) rig.tick(319.5, 239.5, 96);
  const int64_t last_seen_capture = rig.now - kPeriodUs - 100'000;
  int coasting_steps = 0;
  for (int k = 0; k < 6; ++k) {
    rig.frame(0, 0, 0, 100'000, false);
    const PickupCommand cmd = rig.step();
    const int64_t newest_capture = rig.now - kPeriodUs - 100'000;
    if (newest_capture - last_seen_capture <= 600'000) {
      EXPECT_EQ(rig.controller.status().reason_code, Reason::coasting) << k;
      EXPECT_GT(cmd.linear_mps, 0.0f);
      ++coasting_steps;
    } else {
      EXPECT_EQ(rig.controller.status().phase, Phase::lost) << k;
      EXPECT_STREQ(rig.controller.status().reason, "lost, waiting");
      EXPECT_TRUE(is_zero(cmd));
    }
  }
  EXPECT_EQ(coasting_steps, 3);  // frames 200, 400, 600 ms after the sighting
  EXPECT_GT(rig.tick(319.5, 239.5, 96).linear_mps, 0.0f);
  EXPECT_EQ(rig.controller.status().phase, Phase::approach);
}

// Loses a tag last seen at (u, size) after a few sightings: returns the first step after the coast.
PickupCommand lose_tag(Rig& rig, double u, double size) {
  for (int k = 0; k < 5; ++k) rig.tick(u, 239.5, size);
  PickupCommand cmd;
  for (int k = 0; k < 6 && rig.controller.status().phase != Phase::lost; ++k) {
    rig.frame(0, 0, 0, 100'000, false);
    cmd = rig.step();
  }
  EXPECT_EQ(rig.controller.status().phase, Phase::lost);
  return cmd;
}

TEST(PickupController, TagOutByASideIsSearchedForThatWay) {
  // Last estimate's box within edge_margin (40 px) of the right edge: turn right at the search rate
  // without moving forward, until the tag reappears; then phase 1 resumes.
  PickupConfig c = plain_config();
  Rig rig(c);
  rig.start();
  const PickupCommand first = lose_tag(rig, 600, 96);  // box 552..648: over the right margin
  EXPECT_EQ(rig.controller.status().reason_code, Reason::searching);
  EXPECT_FLOAT_EQ(first.yaw_rate_radps, static_cast<float>(-c.search_yaw_rate_radps));
  EXPECT_EQ(first.linear_mps, 0.0f);
  rig.frame(0, 0, 0, 100'000, false);
  EXPECT_FLOAT_EQ(rig.step().yaw_rate_radps, static_cast<float>(-c.search_yaw_rate_radps));
  EXPECT_LT(rig.tick(560, 239.5, 96).yaw_rate_radps, 0.0f);  // the law again: tag right, turn right
  EXPECT_EQ(rig.controller.status().phase, Phase::approach);

  Rig left(c);
  left.start();
  EXPECT_FLOAT_EQ(lose_tag(left, 30, 40).yaw_rate_radps, static_cast<float>(c.search_yaw_rate_radps));
}

TEST(PickupController, TooCloseTagReversesThenSweeps) {
  // Last seen centred at 1.5 times the target size (over search_too_close_factor 0.75): reverse at
  // search_reverse_speed without turning, up to search_reverse_m by odometry; then the sweep: left
  // (no side known) to search_sweep_rad by odometry heading, back right across the start heading to
  // search_sweep_rad on the other side, then on round to the right.
  PickupConfig c = plain_config();
  Rig rig(c);
  rig.start();
  const PickupCommand first = lose_tag(rig, 319.5, 288);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::searching);
  EXPECT_FLOAT_EQ(first.linear_mps, static_cast<float>(-c.search_reverse_speed_mps));
  EXPECT_EQ(first.yaw_rate_radps, 0.0f);
  rig.odom_x = -c.search_reverse_m - 0.01;  // odometry: reversed far enough
  rig.frame(0, 0, 0, 100'000, false);
  rig.step();  // this step's odometry sample arrives with the step
  const float rate = static_cast<float>(c.search_yaw_rate_radps);
  auto search_step = [&] {
    rig.frame(0, 0, 0, 100'000, false);
    const PickupCommand cmd = rig.step();
    EXPECT_EQ(rig.controller.status().reason_code, Reason::searching);
    EXPECT_EQ(cmd.linear_mps, 0.0f);
    return cmd.yaw_rate_radps;
  };
  EXPECT_FLOAT_EQ(search_step(), rate);  // left first
  rig.odom_heading = c.search_sweep_rad - 0.05;
  EXPECT_FLOAT_EQ(search_step(), rate);  // not there yet
  rig.odom_heading = c.search_sweep_rad + 0.01;
  search_step();  // the sample arrives with this step
  EXPECT_FLOAT_EQ(search_step(), -rate);  // back across
  rig.odom_heading = 0.0;
  EXPECT_FLOAT_EQ(search_step(), -rate);
  rig.odom_heading = -c.search_sweep_rad - 0.01;
  search_step();
  EXPECT_FLOAT_EQ(search_step(), -rate);  // and on round to the right
  rig.odom_heading = -3.0;
  EXPECT_FLOAT_EQ(search_step(), -rate);
}

TEST(PickupController, SweepFallsBackOnTimeWithoutOdometryHeading) {
  // Heading odometry stuck at 0: each sweep leg still ends, after twice its nominal time (angle /
  // rate) plus the round trip, so the search never turns one way only.
  PickupConfig c = plain_config();
  Rig rig(c);
  rig.start();
  lose_tag(rig, 600, 96);  // out by the right edge: right first
  const float rate = static_cast<float>(c.search_yaw_rate_radps);
  std::vector<float> yaw;
  for (int k = 0; k < 40; ++k) {
    rig.frame(0, 0, 0, 100'000, false);
    yaw.push_back(rig.step().yaw_rate_radps);
  }
  // Leg 1: 2 * 1 rad / 0.5 rad/s = 4 s = 20 steps to the right (lose_tag's step and yaw[0..18]),
  // then left for up to 8 s.
  EXPECT_FLOAT_EQ(yaw[0], -rate);
  EXPECT_FLOAT_EQ(yaw[18], -rate);
  EXPECT_FLOAT_EQ(yaw[19], rate);
  EXPECT_FLOAT_EQ(yaw[39], rate);
}

TEST(PickupController, MovingTagIsSearchedWhereThePredictionSaysAtOnce) {
  // With prediction: a tag moving right across the image at 200 px/s (1 m away, about 0.33 m/s)
  // vanishes mid-image. The tracker predicts it right of centre: the search turns right at once,
  // without the occlusion wait. Without prediction the same sightings are an occlusion: wait.
  for (const bool predict : {true, false}) {
    PickupConfig c;
    c.predict = predict;
    c.feed_forward = predict;
    Rig rig(c);
    rig.start();
    for (int k = 0; k < 6; ++k) rig.tick(239.5 + 40.0 * k, 239.5, 96);
    PickupCommand cmd;
    for (int k = 0; k < 8 && rig.controller.status().phase != Phase::lost; ++k) {
      rig.frame(0, 0, 0, 100'000, false);
      cmd = rig.step();
    }
    ASSERT_EQ(rig.controller.status().phase, Phase::lost) << predict;
    if (predict) {
      EXPECT_EQ(rig.controller.status().reason_code, Reason::searching);
      EXPECT_LT(cmd.yaw_rate_radps, 0.0f);
    } else {
      EXPECT_EQ(rig.controller.status().reason_code, Reason::lost_waiting);
      EXPECT_TRUE(is_zero(cmd));
    }
  }
}

TEST(PickupController, SearchIsBoundedInTimeAndOffForOcclusions) {
  PickupConfig c = plain_config();
  c.search_timeout_us = 1'000'000;
  Rig rig(c);
  rig.start();
  lose_tag(rig, 620, 60);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::searching);
  for (int k = 0; k < 6; ++k) {
    rig.frame(0, 0, 0, 100'000, false);
    rig.step();
  }
  EXPECT_EQ(rig.controller.status().reason_code, Reason::lost_waiting);
  rig.frame(0, 0, 0, 100'000, false);
  EXPECT_TRUE(is_zero(rig.step()));

  // Vanished mid-image: an occlusion, waited for in place (the "stop and wait") for
  // occlusion_wait_us (1.5 s); then searched: 120 px is over half the target, so reverse; 30 px
  // left of the target (over the 10 px tolerance), so turn left as well.
  Rig occluded(plain_config());
  occluded.start();
  EXPECT_TRUE(is_zero(lose_tag(occluded, 289.5, 120)));
  EXPECT_EQ(occluded.controller.status().reason_code, Reason::lost_waiting);
  int waited = 0;
  PickupCommand after;
  for (; waited < 30 && occluded.controller.status().reason_code == Reason::lost_waiting; ++waited) {
    occluded.frame(0, 0, 0, 100'000, false);
    after = occluded.step();
    if (occluded.controller.status().reason_code == Reason::lost_waiting) {
      EXPECT_TRUE(is_zero(after));
    }
  }
  EXPECT_GE(waited, 7);  // 1.5 s at 5 Hz, from the step that declared it lost
  EXPECT_LE(waited, 9);
  EXPECT_EQ(occluded.controller.status().reason_code, Reason::searching);
  EXPECT_LT(after.linear_mps, 0.0f);
  EXPECT_GT(after.yaw_rate_radps, 0.0f);

  // search_timeout_us = 0 turns the search off.
  PickupConfig off = plain_config();
  off.search_timeout_us = 0;
  Rig never(off);
  never.start();
  EXPECT_TRUE(is_zero(lose_tag(never, 620, 60)));
  EXPECT_EQ(never.controller.status().reason_code, Reason::lost_waiting);

  // Frames stopping during a search stop it.
  Rig blind(plain_config());
  blind.start();
  lose_tag(blind, 620, 60);
  for (int k = 0; k < 9; ++k) blind.step();  // 1.8 s without frames
  EXPECT_EQ(blind.controller.status().reason_code, Reason::no_frames);
  EXPECT_TRUE(is_zero(blind.step()));
}

TEST(PickupController, NoFramesAtAllStops) {
  // frame_timeout 1.5 s: with frames stopping entirely, the controller stops with "no camera frames".
  Rig rig;
  rig.start();
  rig.tick(319.5, 239.5, 96);
  for (int k = 0; k < 9; ++k) rig.step();  // 1.8 s without frames
  EXPECT_EQ(rig.controller.status().phase, Phase::lost);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::no_frames);
  EXPECT_TRUE(is_zero(rig.step()));
}

TEST(PickupController, NeverSeenTagEndsInLostWaiting) {
  // Nothing visible after start: waiting, then lost after coast + frame timeout (2.1 s = 11 steps).
  Rig rig;
  rig.start();
  for (int k = 0; k < 12; ++k) {
    rig.frame(0, 0, 0, 100'000, false);
    EXPECT_TRUE(is_zero(rig.step()));
  }
  EXPECT_EQ(rig.controller.status().phase, Phase::lost);
}

// Drives a rig to the grasp phase at the exact grasp spot.
void reach_grasp(Rig& rig) {
  for (int k = 0; k < 10 && rig.controller.status().phase != Phase::grasp; ++k) {
    rig.tick(319.5, 239.5, 192);
  }
  ASSERT_EQ(rig.controller.status().phase, Phase::grasp);
}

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

TEST(PickupController, CancelStopsAndAbortsAGrasp) {
  Rig rig;
  rig.start();
  EXPECT_GT(rig.tick(319.5, 239.5, 96).linear_mps, 0.0f);
  rig.controller.cancel(rig.now);
  EXPECT_EQ(rig.controller.status().phase, Phase::idle);
  EXPECT_STREQ(rig.controller.status().reason, "cancelled by the operator");
  EXPECT_TRUE(is_zero(rig.tick(319.5, 239.5, 96)));
  // Start again, commit, cancel: one abort_grasp, then plain zero commands.
  rig.start();
  reach_grasp(rig);
  rig.controller.cancel(rig.now);
  const PickupCommand abort = rig.step();
  EXPECT_TRUE(abort.abort_grasp);
  EXPECT_FALSE(abort.grasp);
  EXPECT_FALSE(rig.step().abort_grasp);
}

TEST(PickupController, MovingTargetIsNotCommittedTo) {
  // The tag stays at the grasp spot in the image while the robot's odometry says it advances 0.04 m
  // per step (0.2 m/s): the target moves at 0.2 m/s in the odometry frame, faster than 0.05 m/s, so the
  // controller keeps servoing ("target still moving") instead of committing.
  Rig rig;
  rig.start();
  for (int k = 0; k < 10; ++k) {
    rig.odom_x += 0.04;
    rig.tick(319.5, 239.5, 192);
  }
  EXPECT_EQ(rig.controller.status().phase, Phase::align_height);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::target_moving);
  EXPECT_NEAR(rig.controller.status().target_speed_mps, 0.2, 0.03);
}

TEST(PickupController, BadInputIsCountedNotUsed) {
  PickupConfig c;
  c.target_tag_id = 7;
  Rig rig(c);
  rig.start();
  rig.frame(319.5, 239.5, 96, 100'000, true, 3);  // another tag
  rig.step();
  EXPECT_EQ(rig.controller.counters().features_other_tag, 1u);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::waiting_for_tag);
  rig.frame(319.5, 239.5, -5);              // size <= 0
  rig.frame(std::nan(""), 239.5, 96);       // not finite
  rig.frame(319.5, 239.5, 96, 50'000);      // accepted
  rig.frame(319.5, 239.5, 96, 150'000);     // older than the previous one: out of order
  rig.step();
  EXPECT_EQ(rig.controller.counters().features_invalid, 2u);
  EXPECT_EQ(rig.controller.counters().features_out_of_order, 1u);
  EXPECT_EQ(rig.controller.counters().features_accepted, 1u);
  rig.controller.on_robot_motion(RobotMotion{0, 0, 0, 0, 0.5});  // older than the last telemetry
  EXPECT_EQ(rig.controller.counters().motion_rejected, 1u);
  // 40 frames in one period: the pending queue keeps the newest 16.
  for (int k = 0; k < 40; ++k) rig.controller.on_features(Features{true, 319.5, 239.5, 96, 7, rig.now + k});
  EXPECT_EQ(rig.controller.counters().features_dropped_full, 24u);
}

TEST(PickupController, PickupTimeout) {
  PickupConfig c;
  c.pickup_timeout_us = 1'000'000;
  Rig rig(c);
  rig.start();
  for (int k = 0; k < 7; ++k) rig.tick(319.5, 239.5, 96);  // 1.2 s
  EXPECT_EQ(rig.controller.status().phase, Phase::failed);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::pickup_timeout);
}

}  // namespace
}  // namespace fogbot::server::ibvs
