// PickupController with a lost tag: coasting, the search through the controller, no frames.
#include "server/ibvs/pickup_controller.hpp"

#include <vector>

#include <gtest/gtest.h>

#include "tests/server/ibvs/pickup_rig.hpp"

namespace fogbot::server::ibvs {
namespace {

using testing::is_zero;
using testing::kPeriodUs;
using testing::lose_tag;
using testing::plain_config;
using testing::Rig;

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

TEST(PickupController, SearchIsBoundedInTimeEndsInTheScanAndIsOffForOcclusions) {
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
  // The search found nothing in its second: the full scan goes on from there (turning), and its
  // end fails the pickup with the reason instead of a silent wait.
  EXPECT_EQ(rig.controller.status().reason_code, Reason::scanning);
  rig.frame(0, 0, 0, 100'000, false);
  EXPECT_NE(rig.step().yaw_rate_radps, 0.0f);
  for (int k = 0; k < 1000 && rig.controller.status().phase != Phase::failed; ++k) {
    rig.frame(0, 0, 0, 100'000, false);
    rig.step();
  }
  EXPECT_EQ(rig.controller.status().phase, Phase::failed);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::tag_not_found);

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

TEST(PickupController, NeverSeenTagIsScannedForAfterTheWait) {
  // Nothing visible after start: waiting for coast + frame timeout (2.1 s = 11 steps), then lost and
  // scanning (pickup_controller_scan_test.cpp), turning left.
  Rig rig;
  rig.start();
  for (int k = 0; k < 11; ++k) {
    rig.frame(0, 0, 0, 100'000, false);
    EXPECT_TRUE(is_zero(rig.step()));
    EXPECT_EQ(rig.controller.status().reason_code, Reason::waiting_for_tag);
  }
  rig.frame(0, 0, 0, 100'000, false);
  EXPECT_GT(rig.step().yaw_rate_radps, 0.0f);
  EXPECT_EQ(rig.controller.status().phase, Phase::lost);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::scanning);
}

}  // namespace
}  // namespace fogbot::server::ibvs
