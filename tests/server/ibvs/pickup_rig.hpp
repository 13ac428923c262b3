#pragma once
// Test support for the PickupController tests: a controller on a static robot (odometry "at the
// origin" unless a test moves it), frames with a fixed latency, pixel coordinates given directly.
#include <cstdint>

#include <gtest/gtest.h>

#include "server/ibvs/pickup_controller.hpp"

namespace fogbot::server::ibvs::testing {

constexpr int64_t kPeriodUs = 200'000;  // 5 Hz

// Telemetry comes with every step (at odom_x, odom_heading), a frame `latency_us` after its capture.
struct Rig {
  explicit Rig(PickupConfig config = PickupConfig{}) : controller(config, CameraModel{}) {
    controller.set_round_trip_us(0);
  }
  void start() { controller.start(now); }
  void frame(double u, double v, double size, int64_t latency_us = 100'000, bool visible = true,
             int id = 7) {
    controller.on_features(Features{visible, u, v, size, id, now - latency_us, std::nullopt});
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

inline PickupConfig plain_config() {
  // The law alone: no prediction, no scheduling, no robot lag, lambda 1 per second.
  PickupConfig c;
  c.predict = false;
  c.schedule_gain = false;
  c.robot_response_us = 0;
  c.lambda_per_s = 1.0;
  return c;
}

inline bool is_zero(const PickupCommand& c) {
  return c.linear_mps == 0 && c.yaw_rate_radps == 0 && c.height_rate_mps == 0;
}

// Loses a tag last seen at (u, size) after a few sightings: returns the first step after the coast.
inline PickupCommand lose_tag(Rig& rig, double u, double size) {
  for (int k = 0; k < 5; ++k) rig.tick(u, 239.5, size);
  PickupCommand cmd;
  for (int k = 0; k < 6 && rig.controller.status().phase != Phase::lost; ++k) {
    rig.frame(0, 0, 0, 100'000, false);
    cmd = rig.step();
  }
  EXPECT_EQ(rig.controller.status().phase, Phase::lost);
  return cmd;
}

// Drives a rig to the grasp phase at the exact grasp spot.
inline void reach_grasp(Rig& rig) {
  for (int k = 0; k < 10 && rig.controller.status().phase != Phase::grasp; ++k) {
    rig.tick(319.5, 239.5, 192);
  }
  ASSERT_EQ(rig.controller.status().phase, Phase::grasp);
}

// Two rigs searching for a tag lost to the right (lose_tag(rig, 600, 96)), b's clock possibly ahead of
// a's, fed the same 30 periods: turning right by odometry, the tag seen again from the 10th period,
// moving towards the centre and growing. Both give the same commands and status, bit for bit, and
// end servoing in phase 1.
inline void expect_found_again_alike(Rig& a, Rig& b) {
  for (int k = 0; k < 30; ++k) {
    const bool visible = k >= 10;
    for (Rig* r : {&a, &b}) {
      r->odom_heading = -0.1 * k;
      r->frame(560 - 5.0 * (k - 10), 239.5, 96 + 4.0 * (k - 10), 100'000, visible);
    }
    const PickupCommand ca = a.step();
    const PickupCommand cb = b.step();
    EXPECT_EQ(ca.linear_mps, cb.linear_mps) << k;
    EXPECT_EQ(ca.yaw_rate_radps, cb.yaw_rate_radps) << k;
    EXPECT_EQ(ca.height_rate_mps, cb.height_rate_mps) << k;
    EXPECT_EQ(ca.grasp, cb.grasp) << k;
    EXPECT_EQ(ca.abort_grasp, cb.abort_grasp) << k;
    EXPECT_EQ(a.controller.status().phase, b.controller.status().phase) << k;
    EXPECT_EQ(a.controller.status().reason_code, b.controller.status().reason_code) << k;
    EXPECT_EQ(a.controller.status().size_px, b.controller.status().size_px) << k;
    EXPECT_EQ(a.controller.status().elapsed_s, b.controller.status().elapsed_s) << k;
  }
  EXPECT_EQ(a.controller.status().phase, Phase::approach);  // found again and servoing
  EXPECT_EQ(a.controller.counters().steps, b.controller.counters().steps);
}

}  // namespace fogbot::server::ibvs::testing
