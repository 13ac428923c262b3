// Commands to and reports from the robot's low-level (200 Hz) controller. Pure value types.
#pragma once

#include <cstdint>

namespace fogbot::sim {

/// Arm actions. An action starts when BalancerCommand::arm changes to it (an edge, so a command
/// repeated every tick starts it once); `none` starts nothing.
enum class ArmAction : uint8_t { none, grasp, release, clap, disco };

/// Set-points for the low-level controller. Out-of-range values are clamped (and counted) by it.
struct BalancerCommand {
  double linear_mps = 0.0;      ///< forward speed of the wheel axle
  double yaw_rate_radps = 0.0;  ///< positive = turn left (about world +z)
  double height_m = 0.34;       ///< hip-to-wheel-axle distance, RobotModel min..max_height_m()
  ArmAction arm = ArmAction::none;
};

/// Where the arm sequencer is.
enum class ArmPhase : uint8_t {
  idle,       ///< arms at the idle pose (raised)
  moving,     ///< grasp: reaching forward with open hands
  closing,    ///< grasp: closing the hands on the box
  lifting,    ///< grasp: lifting with the hands closed
  holding,    ///< the box is held (both hands blocked by it)
  releasing,  ///< lowering, opening, returning to idle
  failed,     ///< the last grasp closed on nothing or lost the box; returning to idle
  preset,     ///< clap or disco in progress
};

/// What the robot's own sensors and controller report (never the simulator's true state).
struct RobotState {
  int64_t time_us = 0;
  double linear_mps = 0.0;      ///< estimated forward speed (wheel encoders + gyro)
  double yaw_rate_radps = 0.0;  ///< gyro about the estimated vertical
  double height_m = 0.0;        ///< hip-to-axle distance from the measured knee angle
  double lean_rad = 0.0;        ///< paper eqs. (2)-(3), signed: positive = CoM ahead of the axle
  double pitch_rad = 0.0;       ///< chassis pitch from the gravity estimate, positive = nose down
  double odom_x_m = 0.0;        ///< wheel odometry from the start pose, start frame
  double odom_y_m = 0.0;
  double odom_heading_rad = 0.0;
  bool fallen = false;          ///< |pitch| beyond the fall limit: wheels are switched off
  ArmPhase arm = ArmPhase::idle;
  bool box_grasped = false;     ///< both hands blocked by the box (servo error), see arm_motion.hpp
};

/// Copies the motion a RobotState reports (speeds, height, lean, pitch, odometry) into a message that
/// names those fields alike (the UDP link's balancer_state, the serial link's state), converted to the
/// message's field type.
template <typename Message>
void copy_reported_motion(const RobotState& s, Message& m) {
  using Field = decltype(m.linear_mps);
  m.linear_mps = static_cast<Field>(s.linear_mps);
  m.yaw_rate_radps = static_cast<Field>(s.yaw_rate_radps);
  m.height_m = static_cast<Field>(s.height_m);
  m.lean_rad = static_cast<Field>(s.lean_rad);
  m.pitch_rad = static_cast<Field>(s.pitch_rad);
  m.odom_x_m = static_cast<Field>(s.odom_x_m);
  m.odom_y_m = static_cast<Field>(s.odom_y_m);
  m.odom_heading_rad = static_cast<Field>(s.odom_heading_rad);
}

const char* to_string(ArmAction action);
const char* to_string(ArmPhase phase);

}  // namespace fogbot::sim
