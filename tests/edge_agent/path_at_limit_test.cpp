#include "edge_agent/path_at_limit.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::edge {
namespace {

constexpr SpeedLimits kLimits{0.5, 1.0};
constexpr std::int64_t kTickUs = 5000;

TEST(PathAtLimit, AStraightLineTakesItsLengthOverTheLinearLimit) {
  PathAtLimit path(kLimits);
  // 2 m at 0.25 m/s (half the limit) over 8 s, fed every 5 ms tick.
  for (std::int64_t t = 0; t <= 8'000'000; t += kTickUs) path.on_pose(t, 0.25 * static_cast<double>(t) * 1e-6, 0, 0);
  EXPECT_NEAR(path.length_m(), 2.0, 1e-9);
  EXPECT_NEAR(path.rotation_rad(), 0.0, 1e-12);
  EXPECT_NEAR(path.at_limit_s(), 4.0, 1e-9);  // 2 m / 0.5 m/s
}

TEST(PathAtLimit, ATurnInPlaceTakesItsAngleOverTheYawLimitAcrossTheWrap) {
  PathAtLimit path(kLimits);
  // From 170 degrees through the +-180 wrap to -170: 20 degrees, not 340.
  const double from = 170.0 * M_PI / 180.0;
  for (int i = 0; i <= 20; ++i) {
    const double yaw = std::remainder(from + static_cast<double>(i) * M_PI / 180.0, 2.0 * M_PI);
    path.on_pose(static_cast<std::int64_t>(i) * 100'000, 1.0, 2.0, yaw);
  }
  EXPECT_NEAR(path.rotation_rad(), 20.0 * M_PI / 180.0, 1e-9);
  EXPECT_NEAR(path.length_m(), 0.0, 1e-12);
  EXPECT_NEAR(path.at_limit_s(), 20.0 * M_PI / 180.0 / kLimits.yaw_radps, 1e-9);
}

TEST(PathAtLimit, EachSegmentCountsTheAxisThatBinds) {
  PathAtLimit path(kLimits, 100'000);
  path.on_pose(0, 0, 0, 0);
  path.on_pose(100'000, 0.1, 0, 0.01);  // linear binds: 0.2 s, not 0.01 s
  path.on_pose(200'000, 0.1, 0.01, 0.51);  // yaw binds: 0.5 s, not 0.02 s
  EXPECT_NEAR(path.at_limit_s(), 0.2 + 0.5, 1e-9);
  EXPECT_NEAR(path.length_m(), 0.1 + 0.01, 1e-9);
}

TEST(PathAtLimit, SwayWithinASamplePeriodIsNotCountedAsPath) {
  PathAtLimit path(kLimits, 100'000);
  // Standing still and swaying 5 mm back and forth every tick for 1 s: only the 100 ms samples count,
  // and they all fall on the same phase of the 20 ms sway.
  for (std::int64_t t = 0; t <= 1'000'000; t += kTickUs) {
    const double sway = 0.005 * std::sin(2.0 * M_PI * static_cast<double>(t) / 20'000.0);
    path.on_pose(t, sway, 0, 0);
  }
  EXPECT_LT(path.length_m(), 1e-9);
}

TEST(PathAtLimit, AClosedPathIgnoresLaterPosesAndBadPosesAreSkipped) {
  PathAtLimit path(kLimits, 100'000);
  path.on_pose(0, 0, 0, 0);
  path.on_pose(100'000, std::nan(""), 0, 0);
  path.on_pose(200'000, 0.3, 0, 0);
  path.close();
  path.on_pose(300'000, 5.0, 0, 0);
  EXPECT_TRUE(path.closed());
  EXPECT_NEAR(path.length_m(), 0.3, 1e-12);
  EXPECT_NEAR(path.at_limit_s(), 0.6, 1e-12);
}

TEST(PathAtLimit, RefusesLimitsThatCannotBeDivided) {
  EXPECT_THROW(PathAtLimit(SpeedLimits{0, 1}), std::invalid_argument);
  EXPECT_THROW(PathAtLimit(SpeedLimits{1, std::nan("")}), std::invalid_argument);
  EXPECT_THROW(PathAtLimit(kLimits, 0), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::edge
