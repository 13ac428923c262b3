#include "edge_agent/core/height_control.hpp"

#include <gtest/gtest.h>

namespace fogbot::edge {
namespace {

constexpr double kDt = 0.005;

HeightControl make() {
  EdgeConfig config;
  return HeightControl(config.height, config.height_rate);
}

TEST(HeightControl, StartsAtConfiguredHeight) {
  HeightControl height = make();
  EXPECT_DOUBLE_EQ(height.height_m(), 0.45);
}

TEST(HeightControl, IntegratesRate) {
  HeightControl height = make();
  for (int i = 0; i < 200; ++i) height.step(0.05, std::nullopt, kDt, false);
  // 1 s at 0.05 m/s minus the jerk-limited start (accel 0.3, jerk 3: reaches 0.05 in ~0.26 s and
  // loses ~0.02 m): 0.45 + 0.05 - ~0.007 = ~0.493 m.
  EXPECT_NEAR(height.height_m(), 0.493, 0.005);
  EXPECT_NEAR(height.rate_mps(), 0.05, 1e-9);
}

TEST(HeightControl, BrakesOntoLimitNeverBeyond) {
  HeightControl height = make();
  double previous = height.height_m();
  for (int i = 0; i < 2000; ++i) {
    height.step(0.10, std::nullopt, kDt, false);  // up at full rate for 10 s
    EXPECT_LE(height.height_m(), 0.60);
    EXPECT_GE(height.height_m(), previous);
    previous = height.height_m();
  }
  EXPECT_NEAR(height.height_m(), 0.60, 1e-3);
  EXPECT_NEAR(height.rate_mps(), 0.0, 1e-3);
  for (int i = 0; i < 4000; ++i) height.step(-0.5, std::nullopt, kDt, false);  // saturated to -0.1
  EXPECT_GE(height.height_m(), 0.30);
  EXPECT_NEAR(height.height_m(), 0.30, 1e-3);
}

TEST(HeightControl, AbsoluteTargetClampedAndReached) {
  HeightControl height = make();
  for (int i = 0; i < 2000; ++i) height.step(0.0, 0.35, kDt, false);
  EXPECT_NEAR(height.height_m(), 0.35, 1e-3);
  for (int i = 0; i < 2000; ++i) height.step(0.0, 5.0, kDt, false);  // clamped to 0.60
  EXPECT_NEAR(height.height_m(), 0.60, 1e-3);
  EXPECT_LE(height.height_m(), 0.60);
}

TEST(HeightControl, EstopHoldsHeightAfterRamp) {
  HeightControl height = make();
  for (int i = 0; i < 200; ++i) height.step(0.05, std::nullopt, kDt, false);
  const double at_estop = height.height_m();
  for (int i = 0; i < 200; ++i) height.step(0.05, std::nullopt, kDt, true);
  // Rate 0.05 m/s with e-stop decel 1.2, jerk 24: stops within ~0.1 s, moving < 5 mm more.
  EXPECT_NEAR(height.rate_mps(), 0.0, 1e-9);
  EXPECT_NEAR(height.height_m(), at_estop, 0.005);
}

TEST(HeightControl, RejectsBadLimits) {
  EdgeConfig config;
  config.height.min_m = 0.6;
  config.height.max_m = 0.3;
  EXPECT_THROW(HeightControl(config.height, config.height_rate), std::invalid_argument);
  config = EdgeConfig{};
  config.height.start_m = 0.7;
  EXPECT_THROW(HeightControl(config.height, config.height_rate), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::edge
