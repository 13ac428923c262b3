#include "sim/carrier.hpp"

#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::sim {
namespace {

CarrierConfig two_points() {
  CarrierConfig config;
  config.waypoint_count = 2;
  config.waypoints[0] = {2.0, 0.0};
  config.waypoints[1] = {2.0, 1.0};
  config.speed_mps = 0.5;
  config.dwell_s = 1.0;
  config.hold_height_m = 0.6;
  return config;
}

TEST(Carrier, WalksWaypointsAtSpeedAfterDwelling) {
  Carrier carrier(two_points(), 1);
  // Dwell 1 s at (2, 0), then 1 m at 0.5 m/s: at t = 2 s half way (2, 0.5), from t = 3 s at (2, 1).
  EXPECT_NEAR(carrier.box_position(500'000).y(), 0.0, 1e-12);
  EXPECT_NEAR(carrier.box_position(2'000'000).y(), 0.5, 1e-9);
  EXPECT_NEAR(carrier.box_position(5'000'000).y(), 1.0, 1e-12);
  EXPECT_NEAR(carrier.box_position(5'000'000).z(), 0.6, 1e-12);
}

TEST(Carrier, DodgesAfterTheGraspCommits) {
  CarrierConfig config = two_points();
  config.waypoint_count = 1;
  config.dodge_on_grasp = true;
  config.dodge_delay_s = 0.5;
  config.dodge_offset_m = {0.0, 0.5};
  Carrier carrier(config, 1);
  carrier.on_grasp_committed(1'000'000);
  // Delay 0.5 s, then 0.5 m at 0.5 m/s: at t = 2 s moved 0.25 m, from t = 2.5 s the full 0.5 m.
  EXPECT_NEAR(carrier.box_position(1'400'000).y(), 0.0, 1e-12);
  EXPECT_NEAR(carrier.box_position(2'000'000).y(), 0.25, 1e-9);
  EXPECT_NEAR(carrier.box_position(3'000'000).y(), 0.5, 1e-12);
  carrier.on_grasp_committed(2'000'000);  // ignored: it already dodges
  EXPECT_NEAR(carrier.box_position(3'000'000).y(), 0.5, 1e-12);
}

TEST(Carrier, RandomPathIsSeededAndBounded) {
  CarrierConfig config = two_points();
  config.random_path = true;
  config.random_waypoints = 5;
  Carrier a(config, 42), b(config, 42), c(config, 43);
  ASSERT_EQ(a.waypoint_count(), 6u);
  bool differs = false;
  for (size_t i = 1; i < a.waypoint_count(); ++i) {
    EXPECT_EQ(a.waypoint(i), b.waypoint(i));
    differs = differs || a.waypoint(i) != c.waypoint(i);
    EXPECT_GE(a.waypoint(i).x(), config.x_min_m);
    EXPECT_LE(a.waypoint(i).x(), config.x_max_m);
    EXPECT_GE(a.waypoint(i).y(), config.y_min_m);
    EXPECT_LE(a.waypoint(i).y(), config.y_max_m);
  }
  EXPECT_TRUE(differs);
}

TEST(Carrier, RejectsBadConfig) {
  CarrierConfig config = two_points();
  config.speed_mps = 0.0;
  EXPECT_THROW(Carrier(config, 1), std::invalid_argument);
  config = two_points();
  config.waypoint_count = 0;
  EXPECT_THROW(Carrier(config, 1), std::invalid_argument);
  config = two_points();
  config.hold_height_m = 3.0;
  EXPECT_THROW(Carrier(config, 1), std::invalid_argument);
  config = two_points();
  config.random_path = true;
  config.x_min_m = 4.0;  // above x_max_m
  EXPECT_THROW(Carrier(config, 1), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::sim
