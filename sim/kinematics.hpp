// Forward kinematics of the robot from measured joint angles and the centre of mass of paper eq. (1).
// Pure: Eigen only. All positions are in the chassis frame (see robot_model.hpp).
#pragma once

#include <array>

#include <Eigen/Core>

#include "sim/robot_model.hpp"

namespace fogbot::sim {

/// Shoulder angles of one arm (conventions in robot_model.hpp).
struct ArmAngles {
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
};

/// Joint angles the servos measure. Both legs move together (height only), so one hip and one knee.
struct JointAngles {
  double hip_rad = 0.0;
  double knee_rad = 0.0;
  std::array<ArmAngles, 2> arms{};  ///< [0] left, [1] right
};

/// Side index and lateral sign: left = +y, right = -y.
enum class Side : int { left = 0, right = 1 };
inline double side_sign(Side side) { return side == Side::left ? 1.0 : -1.0; }

/// Unit vector of a leg link in the sagittal plane at `angle_rad` from +x towards -z.
Eigen::Vector3d link_direction(double angle_rad);

/// One leg: thigh, shin and wheel.
struct LegPoints {
  Eigen::Vector3d hip_m;
  Eigen::Vector3d knee_m;
  Eigen::Vector3d axle_m;
  Eigen::Vector3d com_m;  ///< mass-weighted centre of thigh, shin and wheel
  double mass_kg = 0.0;
};
LegPoints leg_points(const RobotModel& model, Side side, double hip_rad, double knee_rad);

/// Unit vector of an arm (shoulder to hand) for its shoulder angles.
Eigen::Vector3d arm_direction(Side side, const ArmAngles& angles);

/// One arm: shoulder, hand centre and centre of mass (half length).
struct ArmPoints {
  Eigen::Vector3d shoulder_m;
  Eigen::Vector3d hand_m;
  Eigen::Vector3d com_m;
  double mass_kg = 0.0;
};
ArmPoints arm_points(const RobotModel& model, Side side, const ArmAngles& angles);

/// Paper eq. (1): x_CoM = sum_i m_i x_i / sum_i m_i over i = arms, legs (with wheels), control box.
struct CenterOfMass {
  Eigen::Vector3d com_m;       ///< whole-robot centre of mass
  Eigen::Vector3d axle_mid_m;  ///< o_w, the mean of the two wheel centres
  double mass_kg = 0.0;
};
CenterOfMass center_of_mass(const RobotModel& model, const JointAngles& joints);

}  // namespace fogbot::sim
