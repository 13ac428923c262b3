// The controller scanning for a tag never seen since the start (pickup_rig.hpp: a robot whose
// odometry a test turns). Default config: coast 0.6 s + frame time-out 1.5 s of "waiting for the
// tag" first, then a full turn left at 0.5 rad/s, a 1 m reverse, a second turn, then failed.
#include <cmath>

#include <gtest/gtest.h>

#include "tests/server/ibvs/pickup_rig.hpp"

namespace fogbot::server::ibvs {
namespace {

using testing::is_zero;
using testing::plain_config;
using testing::Rig;

// Steps with frames that do not show the tag, the robot turning as commanded (odometry follows the
// command exactly, 200 ms a step); returns the number of steps until `until` holds (at most max).
template <class Until>
int scan_steps(Rig& rig, int max, Until until) {
  int k = 0;
  for (; k < max && !until(); ++k) {
    rig.frame(0, 0, 0, 100'000, false);
    const PickupCommand c = rig.step();
    rig.odom_heading = wrap_angle(rig.odom_heading + 0.2 * c.yaw_rate_radps);
    rig.odom_x += 0.2 * c.linear_mps;  // heading changes only in the turns; the reverse is straight
  }
  return k;
}

TEST(PickupControllerScan, ATagNeverSeenIsScannedForAndFoundWhileTurning) {
  Rig rig(plain_config());
  rig.start();
  // "waiting for the tag" for coast + frame time-out = 2.1 s: 11 steps (the 12th is over 2.1 s).
  const int waited = scan_steps(rig, 20, [&] { return rig.controller.status().phase == Phase::lost; });
  EXPECT_EQ(waited, 12);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::scanning);
  EXPECT_EQ(std::string(rig.controller.status().reason), "tag not seen yet, scanning");
  // Turning left at 0.5 rad/s; after 2 s (1 rad) the tag comes into view: phase 1 resumes.
  scan_steps(rig, 10, [] { return false; });
  EXPECT_NEAR(rig.odom_heading, 1.0 + 0.1, 1e-6);  // the first scan step turned too
  rig.tick(330, 239.5, 96);
  EXPECT_EQ(rig.controller.status().phase, Phase::approach);
  EXPECT_EQ(rig.controller.status().reason_code, Reason::centring);
}

TEST(PickupControllerScan, AScanThatFindsNothingFailsThePickupWithTheReason) {
  Rig rig(plain_config());
  rig.start();
  // 12 steps waiting, 63 turning (0.1 rad each, to 2 pi), 15 reversing (0.35 m/s * 0.2 s = 7 cm a
  // step, to 1 m), 63 turning again: about 153 steps, 30.6 s.
  const int steps = scan_steps(rig, 400, [&] { return rig.controller.status().phase == Phase::failed; });
  EXPECT_GE(steps, 145);
  EXPECT_LE(steps, 160);
  const PickupStatus status = rig.controller.status();
  EXPECT_EQ(status.reason_code, Reason::tag_not_found);
  EXPECT_EQ(status.last_failure_code, Reason::tag_not_found);
  EXPECT_EQ(std::string(status.reason), "no tag found");
  EXPECT_NEAR(status.elapsed_s, 0.2 * steps, 0.41);
  EXPECT_NEAR(rig.odom_x, -1.0, 0.08);  // the reverse, by odometry
  // Failed: zero command and no further change.
  EXPECT_TRUE(is_zero(rig.step()));
  EXPECT_EQ(rig.controller.status().phase, Phase::failed);
}

TEST(PickupControllerScan, FramesStoppingStopTheScanAndTheirReturnRestartsIt) {
  Rig rig(plain_config());
  rig.start();
  scan_steps(rig, 20, [&] { return rig.controller.status().reason_code == Reason::scanning; });
  for (int k = 0; k < 9; ++k) rig.step();  // 1.8 s without frames
  EXPECT_EQ(rig.controller.status().reason_code, Reason::no_frames);
  EXPECT_TRUE(is_zero(rig.step()));
  rig.frame(0, 0, 0, 100'000, false);
  const PickupCommand again = rig.step();
  EXPECT_EQ(rig.controller.status().reason_code, Reason::scanning);
  EXPECT_GT(again.yaw_rate_radps, 0.0f);
}

TEST(PickupControllerScan, FramesDroppingOutAgainAndAgainDoNotExtendTheScan) {
  // Frames stop for 2 s in every 4 s: each return starts the scan again, but the pickup still fails
  // within the first scan's overall bound (55.98 s) plus a period, here by 2.1 + 56.2 s.
  Rig rig(plain_config());
  rig.start();
  int k = 0;
  for (; k < 400 && rig.controller.status().phase != Phase::failed; ++k) {
    if (k % 20 < 10) rig.frame(0, 0, 0, 100'000, false);
    const PickupCommand c = rig.step();
    rig.odom_heading = wrap_angle(rig.odom_heading + 0.2 * c.yaw_rate_radps);
  }
  EXPECT_EQ(rig.controller.status().reason_code, Reason::tag_not_found);
  EXPECT_LE(rig.controller.status().elapsed_s, 2.1 + 55.98 + 0.4);
}

TEST(PickupControllerScan, WithSearchingOffANeverSeenTagIsWaitedFor) {
  PickupConfig off = plain_config();
  off.search_timeout_us = 0;
  Rig rig(off);
  rig.start();
  scan_steps(rig, 20, [&] { return rig.controller.status().phase == Phase::lost; });
  EXPECT_EQ(rig.controller.status().reason_code, Reason::lost_waiting);
  EXPECT_TRUE(is_zero(rig.step()));
}

}  // namespace
}  // namespace fogbot::server::ibvs
