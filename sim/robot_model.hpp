// Mass and length parameters of the simulated Igor-like robot, shared by the ODE model (fogbot_sim) and
// the low-level controller's forward kinematics (fogbot_balance). Sources are listed in docs/sim.md.
//
// Chassis frame: origin at the chassis box centre, x forward, y left, z up. Joint conventions:
//   hip_rad    rotation of the thigh about the chassis +y axis, measured from the chassis +x axis
//              towards -z: the thigh points along (cos hip, 0, -sin hip).
//   knee_rad   flexion of the shin relative to the thigh (shin angle = hip - knee).
//   With hip = (pi + knee) / 2 the wheel axle sits straight below the hip, so the body stays level
//   when the pendulum is upright (Igor's rule).
//   arm pitch  rotation of the arm about the chassis +y axis (positive: hand down), arm yaw positive
//              = hand outwards (left arm towards +y, right arm towards -y), both zero = arm forward.
#pragma once

#include <numbers>

namespace fogbot::sim {

struct RobotModel {
  // Wheels (HEBI Igor: 0.10 m radius, 0.43 m wheelbase).
  double wheel_radius_m = 0.10;
  double wheelbase_m = 0.43;
  double wheel_mass_kg = 0.6;  // wheel + X8 actuator, per side

  // Chassis ("control box"): about 6 kg.
  double chassis_mass_kg = 6.0;
  double chassis_size_x_m = 0.20;
  double chassis_size_y_m = 0.30;
  double chassis_size_z_m = 0.22;

  // Legs: two equal links per side; hip at the bottom of the chassis.
  double hip_z_m = -0.11;
  double thigh_length_m = 0.25;
  double shin_length_m = 0.25;
  double thigh_mass_kg = 0.9;  // per side
  double shin_mass_kg = 0.9;   // per side
  double knee_min_rad = 0.65;  // Igor's knee range
  double knee_max_rad = 2.65;

  // Arms: one link per side on a two-axis shoulder (pitch, yaw), a spherical hand at the tip.
  double shoulder_x_m = 0.06;
  double shoulder_y_m = 0.22;  // magnitude; left +, right -
  double shoulder_z_m = 0.05;
  double arm_length_m = 0.60;  // shoulder to hand centre
  double arm_mass_kg = 1.0;    // per side, centre of mass at half length
  double hand_radius_m = 0.04;
  double arm_pitch_min_rad = -1.6;
  double arm_pitch_max_rad = 1.6;
  double arm_yaw_min_rad = -0.45;
  double arm_yaw_max_rad = 0.45;

  // Phone camera on the chassis front, looking along chassis +x.
  double camera_x_m = 0.10;
  double camera_z_m = 0.05;

  /// Hip angle that keeps the body level for a knee angle (Igor: hip = (pi + knee) / 2).
  static double level_hip_rad(double knee_rad) { return (std::numbers::pi + knee_rad) / 2.0; }
  /// Hip-to-axle distance for a knee angle with the level hip: 2 l cos(knee / 2) for equal links.
  double leg_height_m(double knee_rad) const;
  /// Inverse of leg_height_m, clamped to the knee range.
  double knee_for_height_rad(double height_m) const;
  double min_height_m() const { return leg_height_m(knee_max_rad); }
  double max_height_m() const { return leg_height_m(knee_min_rad); }
  double total_mass_kg() const {
    return chassis_mass_kg + 2.0 * (thigh_mass_kg + shin_mass_kg + wheel_mass_kg + arm_mass_kg);
  }
};

}  // namespace fogbot::sim
