#include "edge_agent/core/jerk_limited_ramp.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace fogbot::edge {
namespace {

constexpr double kDt = 0.005;
const RampLimits kLimits{1.0, 2.0, 5.0, 20.0};  // accel 1, decel 2 m/s^2; jerk 5, decel jerk 20 m/s^3

int ticks_to_reach(JerkLimitedRamp& ramp, double target, const RampLimits& limits) {
  for (int i = 1; i <= 100000; ++i) {
    ramp.step(target, kDt, limits);
    if (ramp.settled(target)) return i;
  }
  return -1;
}

TEST(JerkLimitedRamp, ReachesTargetWithoutOvershoot) {
  JerkLimitedRamp ramp;
  double peak = 0.0;
  for (int i = 0; i < 400; ++i) peak = std::max(peak, ramp.step(0.5, kDt, kLimits));
  // 0 -> 0.5 m/s at accel 1 with jerk 5: jerk phases 0.2 s each, ~0.7 s total, 2 s is plenty.
  EXPECT_DOUBLE_EQ(ramp.value(), 0.5);
  EXPECT_LE(peak, 0.5);
  EXPECT_EQ(ramp.rate(), 0.0);
}

TEST(JerkLimitedRamp, DecelerationIsSharperThanAcceleration) {
  JerkLimitedRamp up;
  const int up_ticks = ticks_to_reach(up, 0.5, kLimits);
  const int down_ticks = ticks_to_reach(up, 0.0, kLimits);
  // Up: 0.5 m/s with a=1, j=5: t = v/a + a/j = 0.5 + 0.2 = 0.7 s = 140 ticks.
  // Down: a=2, j=20; 0.5 >= a^2/j = 0.2, so full decel is reached and t = v/a + a/j = 0.25 + 0.1
  // = 0.35 s = 70 ticks. Allow a few ticks of discretisation.
  EXPECT_NEAR(up_ticks, 140, 6);
  EXPECT_NEAR(down_ticks, 70, 6);
  EXPECT_LT(down_ticks, up_ticks);
}

TEST(JerkLimitedRamp, AccelerationAndJerkBounded) {
  JerkLimitedRamp ramp;
  double previous_value = 0.0;
  double previous_rate = 0.0;
  for (int i = 0; i < 300; ++i) {
    ramp.step(0.5, kDt, kLimits);
    // |dv| <= accel * dt = 0.005 per tick; |da| <= jerk * dt = 0.025 per tick, except on the
    // landing tick, which drops the remaining rate: under two jerk steps (0.05) by the braking law.
    EXPECT_LE(std::abs(ramp.value() - previous_value), 1.0 * kDt + 1e-12);
    const double jerk_bound = ramp.settled(0.5) ? 2.0 * 5.0 * kDt : 5.0 * kDt;
    EXPECT_LE(std::abs(ramp.rate() - previous_rate), jerk_bound + 1e-9);
    previous_value = ramp.value();
    previous_rate = ramp.rate();
  }
}

TEST(JerkLimitedRamp, StopWhileAcceleratingIsMonotoneNeverJumps) {
  JerkLimitedRamp ramp;
  for (int i = 0; i < 40; ++i) ramp.step(0.5, kDt, kLimits);  // mid-acceleration
  ASSERT_GT(ramp.rate(), 0.0);
  double previous = ramp.value();
  const double start = previous;
  int ticks = 0;
  while (!ramp.settled(0.0) && ticks < 1000) {
    ramp.step(0.0, kDt, kLimits);
    ++ticks;
    // Monotone: never grows after the stop. No jump: at most decel * dt = 0.01 m/s per tick.
    EXPECT_LE(ramp.value(), previous);
    EXPECT_LE(previous - ramp.value(), 2.0 * kDt + 1e-12);
    EXPECT_GE(ramp.value(), 0.0);
    previous = ramp.value();
  }
  EXPECT_GT(start, 0.05);
  EXPECT_GT(ticks, 5);  // a ramp, not a step to zero
  EXPECT_TRUE(ramp.settled(0.0));
}

TEST(JerkLimitedRamp, ReversalPassesThroughZeroWithinLimits) {
  JerkLimitedRamp ramp;
  ticks_to_reach(ramp, 0.4, kLimits);
  double previous = ramp.value();
  for (int i = 0; i < 600; ++i) {
    ramp.step(-0.4, kDt, kLimits);
    EXPECT_LE(std::abs(ramp.value() - previous), 2.0 * kDt + 1e-12);  // never over decel * dt
    previous = ramp.value();
  }
  EXPECT_DOUBLE_EQ(ramp.value(), -0.4);
}

TEST(JerkLimitedRamp, EstopLimitsAreSharper) {
  AxisConfig axis{kLimits, 4.0, 80.0, 1.0};
  JerkLimitedRamp normal;
  JerkLimitedRamp estop;
  ticks_to_reach(normal, 0.5, kLimits);
  ticks_to_reach(estop, 0.5, kLimits);
  const int normal_ticks = ticks_to_reach(normal, 0.0, kLimits);
  const int estop_ticks = ticks_to_reach(estop, 0.0, estop_limits(axis));
  // E-stop: a=4, j=80: t = 0.5/4 + 4/80 = 0.175 s = 35 ticks, against 70 for a normal stop.
  EXPECT_NEAR(estop_ticks, 35, 4);
  EXPECT_LT(estop_ticks, normal_ticks);
  EXPECT_GT(estop_ticks, 1);
}

TEST(JerkLimitedRamp, ZeroOrNegativeDtHolds) {
  JerkLimitedRamp ramp(0.3);
  EXPECT_DOUBLE_EQ(ramp.step(0.0, 0.0, kLimits), 0.3);
  EXPECT_DOUBLE_EQ(ramp.step(0.0, -1.0, kLimits), 0.3);
  EXPECT_DOUBLE_EQ(ramp.step(0.0, std::nan(""), kLimits), 0.3);
}

}  // namespace
}  // namespace fogbot::edge
