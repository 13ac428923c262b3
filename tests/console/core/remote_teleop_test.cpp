#include <gtest/gtest.h>

#include <stdexcept>

#include "console/core/remote_teleop.hpp"

namespace fogbot::console {
namespace {

// Hold 300 ms, full speed 0.45 m/s and 1.5 rad/s (the defaults).
constexpr const char* kForward = R"({"linear": {"x": 0.3, "y": 0, "z": 0}, "angular": {"x": 0, "y": 0, "z": 0.5}})";

TEST(TwistJson, ReadsLinearXAndAngularZ) {
  const auto twist = parse_twist_json(kForward);
  ASSERT_TRUE(twist);
  EXPECT_DOUBLE_EQ(twist->linear_x_mps, 0.3);
  EXPECT_DOUBLE_EQ(twist->angular_z_radps, 0.5);
}

TEST(TwistJson, MissingPartsCountAsZero) {
  const auto only_yaw = parse_twist_json(R"({"angular": {"z": -1}})");
  ASSERT_TRUE(only_yaw);
  EXPECT_DOUBLE_EQ(only_yaw->linear_x_mps, 0);
  EXPECT_DOUBLE_EQ(only_yaw->angular_z_radps, -1);
  const auto empty = parse_twist_json("{}");
  ASSERT_TRUE(empty);
  EXPECT_DOUBLE_EQ(empty->linear_x_mps, 0);
}

TEST(TwistJson, RejectsWhatIsNotATwist) {
  EXPECT_FALSE(parse_twist_json(""));
  EXPECT_FALSE(parse_twist_json("not json"));
  EXPECT_FALSE(parse_twist_json("[1, 2]"));
  EXPECT_FALSE(parse_twist_json(R"({"linear": 3})"));
  EXPECT_FALSE(parse_twist_json(R"({"linear": {"x": "fast"}})"));
  EXPECT_FALSE(parse_twist_json(R"({"angular": {"z": null}})"));
  EXPECT_FALSE(parse_twist_json(R"({"linear": {"x": 1e999}})"));  // parses as infinity
}

TEST(RemoteTeleop, ATwistDrivesForItsHoldTimeThenNothing) {
  RemoteTeleop teleop;
  EXPECT_FALSE(teleop.drive(0));
  EXPECT_EQ(teleop.on_twist(kForward, 1'000'000), TwistResult::held);
  const auto drive = teleop.drive(1'000'000);
  ASSERT_TRUE(drive);
  EXPECT_DOUBLE_EQ(drive->linear_mps, 0.3);
  EXPECT_DOUBLE_EQ(drive->yaw_rate_radps, 0.5);
  EXPECT_DOUBLE_EQ(drive->height_rate_mps, 0);
  // Held until 1.0 s + 300 ms.
  EXPECT_TRUE(teleop.drive(1'299'999));
  EXPECT_FALSE(teleop.drive(1'300'000));
  EXPECT_EQ(teleop.received(), 1U);
}

TEST(RemoteTeleop, EachRepeatExtendsTheHold) {
  RemoteTeleop teleop;
  // A 10 Hz panel: messages at 0, 100 and 200 ms hold the drive until 200 + 300 = 500 ms.
  for (const std::int64_t t : {0, 100'000, 200'000}) teleop.on_twist(kForward, t);
  EXPECT_TRUE(teleop.drive(499'999));
  EXPECT_FALSE(teleop.drive(500'000));
}

TEST(RemoteTeleop, AZeroTwistReleasesAtOnce) {
  RemoteTeleop teleop;
  teleop.on_twist(kForward, 0);
  EXPECT_EQ(teleop.on_twist(R"({"linear": {"x": 0}, "angular": {"z": 0}})", 50'000), TwistResult::released);
  EXPECT_FALSE(teleop.drive(50'000));
}

TEST(RemoteTeleop, ClampsToFullSpeed) {
  RemoteTeleop teleop;
  // The panel's default button value is 1: 1 m/s forward is clamped to 0.45, -3 rad/s to -1.5.
  teleop.on_twist(R"({"linear": {"x": 1}, "angular": {"z": -3}})", 0);
  const auto drive = teleop.drive(0);
  ASSERT_TRUE(drive);
  EXPECT_DOUBLE_EQ(drive->linear_mps, 0.45);
  EXPECT_DOUBLE_EQ(drive->yaw_rate_radps, -1.5);
}

TEST(RemoteTeleop, ABadMessageIsCountedAndChangesNothing) {
  RemoteTeleop teleop;
  teleop.on_twist(kForward, 0);
  EXPECT_EQ(teleop.on_twist("{", 100'000), TwistResult::rejected);
  EXPECT_EQ(teleop.rejected(), 1U);
  // The hold of the good message (until 300 ms) is neither extended nor cut.
  EXPECT_TRUE(teleop.drive(299'999));
  EXPECT_FALSE(teleop.drive(300'000));
}

TEST(RemoteTeleop, RefusesABadConfiguration) {
  RemoteTeleopConfig config;
  config.hold_us = 0;
  EXPECT_THROW(RemoteTeleop{config}, std::invalid_argument);
  config = {};
  config.max_linear_mps = -1;
  EXPECT_THROW(RemoteTeleop{config}, std::invalid_argument);
  config = {};
  config.max_yaw_rate_radps = 0;
  EXPECT_THROW(RemoteTeleop{config}, std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::console
