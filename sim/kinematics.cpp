#include "sim/kinematics.hpp"

#include <algorithm>
#include <cmath>

namespace fogbot::sim {

double RobotModel::leg_height_m(double knee_rad) const {
  return (thigh_length_m + shin_length_m) * std::cos(knee_rad / 2.0);
}

double RobotModel::knee_for_height_rad(double height_m) const {
  const double ratio = std::clamp(height_m / (thigh_length_m + shin_length_m), -1.0, 1.0);
  return std::clamp(2.0 * std::acos(ratio), knee_min_rad, knee_max_rad);
}

Eigen::Vector3d link_direction(double angle_rad) {
  return {std::cos(angle_rad), 0.0, -std::sin(angle_rad)};
}

LegPoints leg_points(const RobotModel& model, Side side, double hip_rad, double knee_rad) {
  LegPoints leg;
  const double y = side_sign(side) * model.wheelbase_m / 2.0;
  leg.hip_m = {0.0, y, model.hip_z_m};
  const Eigen::Vector3d thigh = link_direction(hip_rad);
  const Eigen::Vector3d shin = link_direction(hip_rad - knee_rad);
  leg.knee_m = leg.hip_m + model.thigh_length_m * thigh;
  leg.axle_m = leg.knee_m + model.shin_length_m * shin;
  const Eigen::Vector3d thigh_com = leg.hip_m + 0.5 * model.thigh_length_m * thigh;
  const Eigen::Vector3d shin_com = leg.knee_m + 0.5 * model.shin_length_m * shin;
  leg.mass_kg = model.thigh_mass_kg + model.shin_mass_kg + model.wheel_mass_kg;
  leg.com_m = (model.thigh_mass_kg * thigh_com + model.shin_mass_kg * shin_com +
               model.wheel_mass_kg * leg.axle_m) /
              leg.mass_kg;
  return leg;
}

Eigen::Vector3d arm_direction(Side side, const ArmAngles& angles) {
  // R_y(pitch) * R_z(+-yaw) * x: (cos p cos y, +-sin y, -sin p cos y).
  const double cy = std::cos(angles.yaw_rad);
  return {std::cos(angles.pitch_rad) * cy, side_sign(side) * std::sin(angles.yaw_rad),
          -std::sin(angles.pitch_rad) * cy};
}

ArmPoints arm_points(const RobotModel& model, Side side, const ArmAngles& angles) {
  ArmPoints arm;
  arm.shoulder_m = {model.shoulder_x_m, side_sign(side) * model.shoulder_y_m, model.shoulder_z_m};
  const Eigen::Vector3d direction = arm_direction(side, angles);
  arm.hand_m = arm.shoulder_m + model.arm_length_m * direction;
  arm.com_m = arm.shoulder_m + 0.5 * model.arm_length_m * direction;
  arm.mass_kg = model.arm_mass_kg;
  return arm;
}

CenterOfMass center_of_mass(const RobotModel& model, const JointAngles& joints) {
  CenterOfMass result;
  Eigen::Vector3d weighted = model.chassis_mass_kg * Eigen::Vector3d::Zero();
  double mass = model.chassis_mass_kg;
  Eigen::Vector3d axle_sum = Eigen::Vector3d::Zero();
  for (const Side side : {Side::left, Side::right}) {
    const LegPoints leg = leg_points(model, side, joints.hip_rad, joints.knee_rad);
    weighted += leg.mass_kg * leg.com_m;
    mass += leg.mass_kg;
    axle_sum += leg.axle_m;
    const ArmPoints arm = arm_points(model, side, joints.arms[static_cast<size_t>(side)]);
    weighted += arm.mass_kg * arm.com_m;
    mass += arm.mass_kg;
  }
  result.com_m = weighted / mass;
  result.axle_mid_m = axle_sum / 2.0;
  result.mass_kg = mass;
  return result;
}

}  // namespace fogbot::sim
