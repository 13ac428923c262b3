#include "sim/kinematics.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace fogbot::sim {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(Kinematics, LevelHipRuleAndHeight) {
  RobotModel model;
  // hip = (pi + knee) / 2: knee 1.65 -> 2.395796.
  EXPECT_NEAR(RobotModel::level_hip_rad(1.65), (kPi + 1.65) / 2.0, 1e-12);
  // h = (0.25 + 0.25) cos(knee / 2): knee 1.65 -> 0.5 cos(0.825) = 0.339278.
  EXPECT_NEAR(model.leg_height_m(1.65), 0.339278, 1e-6);
  // Knee range 0.65..2.65 -> heights 0.5 cos(1.325) = 0.121664 .. 0.5 cos(0.325) = 0.473825.
  EXPECT_NEAR(model.min_height_m(), 0.121664, 1e-6);
  EXPECT_NEAR(model.max_height_m(), 0.473825, 1e-6);
  // Inverse, and clamping to the knee range outside it.
  EXPECT_NEAR(model.knee_for_height_rad(0.339278), 1.65, 1e-5);
  EXPECT_DOUBLE_EQ(model.knee_for_height_rad(0.9), model.knee_min_rad);
  EXPECT_DOUBLE_EQ(model.knee_for_height_rad(0.01), model.knee_max_rad);
}

TEST(Kinematics, LegPointsAtRightAngleKnee) {
  RobotModel model;
  // knee = pi/2, hip = 3 pi/4: thigh along (-0.7071, 0, -0.7071), shin along (0.7071, 0, -0.7071).
  const LegPoints leg = leg_points(model, Side::left, 3.0 * kPi / 4.0, kPi / 2.0);
  // Hip (0, 0.215, -0.11); knee = hip + 0.25 * thigh = (-0.176777, 0.215, -0.286777).
  EXPECT_NEAR(leg.knee_m.x(), -0.176777, 1e-6);
  EXPECT_NEAR(leg.knee_m.y(), 0.215, 1e-12);
  EXPECT_NEAR(leg.knee_m.z(), -0.286777, 1e-6);
  // The axle lies straight below the hip (level-hip rule): (0, 0.215, -0.11 - 0.353553).
  EXPECT_NEAR(leg.axle_m.x(), 0.0, 1e-9);
  EXPECT_NEAR(leg.axle_m.z(), -0.463553, 1e-6);
  // Leg CoM (thigh 0.9 kg, shin 0.9 kg, wheel 0.6 kg): x = -0.066291, z = -0.330971.
  EXPECT_NEAR(leg.com_m.x(), -0.066291, 1e-6);
  EXPECT_NEAR(leg.com_m.z(), -0.330971, 1e-6);
  EXPECT_NEAR(leg.mass_kg, 2.4, 1e-12);
  const LegPoints right = leg_points(model, Side::right, 3.0 * kPi / 4.0, kPi / 2.0);
  EXPECT_NEAR(right.axle_m.y(), -0.215, 1e-12);
}

TEST(Kinematics, ArmDirectionConventions) {
  // Yaw positive = outwards for both arms; pitch positive = hand down.
  const Eigen::Vector3d left_out = arm_direction(Side::left, {0.0, 0.3});
  const Eigen::Vector3d right_out = arm_direction(Side::right, {0.0, 0.3});
  EXPECT_NEAR(left_out.y(), std::sin(0.3), 1e-12);
  EXPECT_NEAR(right_out.y(), -std::sin(0.3), 1e-12);
  const Eigen::Vector3d down = arm_direction(Side::left, {0.5, 0.0});
  EXPECT_NEAR(down.z(), -std::sin(0.5), 1e-12);
  EXPECT_NEAR(down.norm(), 1.0, 1e-12);
  RobotModel model;
  // Hand = shoulder (0.06, 0.22, 0.05) + 0.6 * (1, 0, 0) at pitch = yaw = 0.
  const ArmPoints arm = arm_points(model, Side::left, {0.0, 0.0});
  EXPECT_NEAR(arm.hand_m.x(), 0.66, 1e-12);
  EXPECT_NEAR(arm.com_m.x(), 0.36, 1e-12);
}

TEST(Kinematics, CenterOfMassEquationOne) {
  RobotModel model;
  JointAngles joints;
  joints.knee_rad = kPi / 2.0;
  joints.hip_rad = 3.0 * kPi / 4.0;
  joints.arms = {ArmAngles{0.0, 0.0}, ArmAngles{0.0, 0.0}};
  const CenterOfMass com = center_of_mass(model, joints);
  // Eq. (1): (6 * 0 + 2 * 2.4 * (-0.066291) + 2 * 1.0 * 0.36) / 12.8 = 0.031391 (x);
  //          (2 * 2.4 * (-0.330971) + 2 * 1.0 * 0.05) / 12.8 = -0.116302 (z); y = 0 by symmetry.
  EXPECT_NEAR(com.mass_kg, 12.8, 1e-12);
  EXPECT_NEAR(com.com_m.x(), 0.031391, 1e-6);
  EXPECT_NEAR(com.com_m.y(), 0.0, 1e-12);
  EXPECT_NEAR(com.com_m.z(), -0.116302, 1e-6);
  EXPECT_NEAR(com.axle_mid_m.z(), -0.463553, 1e-6);
  // Raising one arm straight up (pitch -pi/2) moves its CoM from x 0.36 to 0.06 and z 0.05 to
  // 0.35: the total CoM shifts by (-0.3, +0.3) / 12.8 = (-0.023438, +0.023438).
  joints.arms[0].pitch_rad = -kPi / 2.0;
  const CenterOfMass raised = center_of_mass(model, joints);
  EXPECT_NEAR(raised.com_m.x() - com.com_m.x(), -0.3 / 12.8, 1e-9);
  EXPECT_NEAR(raised.com_m.z() - com.com_m.z(), 0.3 / 12.8, 1e-9);
}

}  // namespace
}  // namespace fogbot::sim
