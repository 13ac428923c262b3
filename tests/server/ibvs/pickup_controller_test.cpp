// PickupController through its public API: inputs, phases 1 and 2 with the estimate, cancel, time-outs.
#include "server/ibvs/pickup_controller.hpp"

#include <cmath>

#include <gtest/gtest.h>

#include "tests/server/ibvs/pickup_rig.hpp"

namespace fogbot::server::ibvs {
namespace {

using testing::expect_found_again_alike;
using testing::is_zero;
using testing::kPeriodUs;
using testing::lose_tag;
using testing::plain_config;
using testing::reach_grasp;
using testing::Rig;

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
          rig.controller.on_features(Features{true, truth_u(capture), 239.5, 48.0, 7, capture, std::nullopt});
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
  controller.on_features(Features{true, 319.5, 239.5, 48.0, 7, 500'000, std::nullopt});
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
    controller.on_features(Features{true, 319.5, 239.5, sizes[k], 7, now - 100'000, std::nullopt});
    controller.step(now);
  }
  EXPECT_DOUBLE_EQ(controller.status().size_px, 72.0);
  EXPECT_NEAR(controller.status().delay_s, 0.1 + 0.1 + 0.15, 1e-9);  // raw age + rtt/2 + response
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
  for (int k = 0; k < 40; ++k) rig.controller.on_features(Features{true, 319.5, 239.5, 96, 7, rig.now + k, std::nullopt});
  EXPECT_EQ(rig.controller.counters().features_dropped_full, 24u);
}

TEST(PickupController, TheNamedTagIsFollowedOverTheConfiguredOne) {
  // The robot's configuration names tag 7; the operator's `pickup start 3` names 3: only 3 is used.
  PickupConfig c = plain_config();
  c.target_tag_id = 7;
  Rig rig(c);
  rig.controller.start(rig.now, 3);
  EXPECT_EQ(rig.controller.status().tag_id, 3);
  rig.frame(319.5, 239.5, 96);  // tag 7, the configured one: refused
  rig.step();
  EXPECT_EQ(rig.controller.counters().features_other_tag, 1u);
  EXPECT_EQ(rig.controller.counters().features_accepted, 0u);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::waiting_for_tag);
  rig.frame(400, 239.5, 96, 100'000, true, 3);
  const PickupCommand cmd = rig.step();
  EXPECT_EQ(rig.controller.counters().features_accepted, 1u);
  EXPECT_EQ(rig.controller.status().tag_id, 3);
  EXPECT_LT(cmd.yaw_rate_radps, 0);  // tag 3 is right of the centre line: turn right towards it
  // A restart without a name goes back to the configured tag.
  rig.controller.start(rig.now);
  EXPECT_EQ(rig.controller.status().tag_id, 7);
}

TEST(PickupController, WithoutANameTheFirstTagAcceptedIsKeptToTheEnd) {
  // The caller offers the largest tag in view (target_features); once the controller has accepted
  // tag 5, a larger tag 9 coming into view later is refused: the pickup never switches mid-way.
  Rig rig(plain_config());
  rig.controller.start(rig.now, -1);
  EXPECT_EQ(rig.controller.status().tag_id, -1);
  rig.frame(300, 239.5, 80, 100'000, true, 5);
  rig.step();
  EXPECT_EQ(rig.controller.status().tag_id, 5);
  for (int k = 0; k < 5; ++k) {
    rig.frame(330, 239.5, 150, 100'000, true, 9);
    rig.step();
  }
  EXPECT_EQ(rig.controller.status().tag_id, 5);
  EXPECT_EQ(rig.controller.counters().features_other_tag, 5u);
  EXPECT_EQ(rig.controller.counters().features_accepted, 1u);
  // A new start chooses again.
  rig.controller.start(rig.now, -1);
  rig.frame(330, 239.5, 150, 100'000, true, 9);
  rig.step();
  EXPECT_EQ(rig.controller.status().tag_id, 9);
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

TEST(PickupController, ACopyContinuesExactlyAsTheOriginal) {
  // The controller is a value (the server may hand a robot's state to another process): a copy taken
  // mid-search, fed the same inputs as the original, gives the same commands and status, bit for bit.
  Rig rig(plain_config());
  rig.start();
  lose_tag(rig, 600, 96);  // searching to the right
  ASSERT_EQ(rig.controller.status().reason_code, Reason::searching);
  Rig copy = rig;
  expect_found_again_alike(rig, copy);
}

}  // namespace
}  // namespace fogbot::server::ibvs
