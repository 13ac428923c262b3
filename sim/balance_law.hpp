// The low-level balance law (paper section III) as pure logic: gravity direction from the IMU, the
// lean angle between gravity and the CoM-to-axle line (eqs. 1-3), and Igor's cascade (velocity PID ->
// lean set-point, lean PD -> wheel effort), yaw by differential wheel torque, height by the knees.
// Time is an argument (now_us); nothing here reads a clock or knows about ODE.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <Eigen/Core>

#include "sim/arm_motion.hpp"
#include "sim/balancer_types.hpp"
#include "sim/kinematics.hpp"
#include "sim/lqr.hpp"
#include "sim/robot_model.hpp"
#include "sim/scene_geometry.hpp"

namespace fogbot::sim {

/// Paper eq. (3): psi = acos(L . G / (|L| |G|)), with G the measured "up" direction (the
/// accelerometer's specific force at rest). Unsigned, in [0, pi]; 0 for a zero-length vector.
double lean_angle_eq3(const Eigen::Vector3d& pendulum_m, const Eigen::Vector3d& up);

/// Signed lean in the sagittal plane: the angle from `up` to the pendulum L = x_CoM - o_w (eq. 2),
/// positive when the CoM lies ahead (+x of the chassis, projected on the horizontal) of the axle.
/// Its magnitude equals eq. (3) when L has no lateral component.
double signed_lean_rad(const Eigen::Vector3d& pendulum_m, const Eigen::Vector3d& up);

/// Complementary filter of the up direction in the chassis frame: the gyro rotates the estimate
/// (d up/dt = -omega x up), the accelerometer pulls it back with time constant `time_constant_s`,
/// only while |a| is within `accel_gate_mps2` of g (large accelerations are not gravity).
class GravityFilter {
 public:
  GravityFilter(double time_constant_s, double accel_gate_mps2);
  void update(const Eigen::Vector3d& accel_mps2, const Eigen::Vector3d& gyro_radps, double dt_s);
  const Eigen::Vector3d& up() const { return up_; }
  bool initialised() const { return initialised_; }
  uint64_t gated_samples() const { return gated_samples_; }

 private:
  double time_constant_s_;
  double accel_gate_mps2_;
  Eigen::Vector3d up_{0.0, 0.0, 1.0};
  bool initialised_ = false;
  uint64_t gated_samples_ = 0;
};

/// What the servos and the IMU give the controller every tick.
struct SensorReading {
  int64_t time_us = 0;
  JointAngles joints;
  std::array<double, 2> wheel_angle_rad{};     ///< encoders, wheel relative to the shin, unwrapped
  std::array<double, 2> wheel_rate_radps{};    ///< [0] left, [1] right
  Eigen::Vector3d accel_mps2{0.0, 0.0, 9.81};  ///< specific force, chassis frame
  Eigen::Vector3d gyro_radps{0.0, 0.0, 0.0};   ///< chassis frame
};

/// What the controller asks of the actuators: wheel torques and servo position targets.
struct ActuatorCommand {
  std::array<double, 2> wheel_torque_nm{};  ///< positive rolls the robot forward
  double hip_target_rad = 0.0;
  double knee_target_rad = 0.0;
  std::array<ArmAngles, 2> arm_targets{};
};

/// Which law turns lean and speed into the total wheel torque (docs/sim.md).
///   cascade         Igor's: velocity PI -> lean set-point -> lean PD (the default).
///   state_feedback  LQR on (position error, speed error, lean, lean rate, position error integral)
///                   of the linearised wheeled inverted pendulum (sim/lqr.hpp), gains recomputed as
///                   the CoM moves (knees, arms, a held box).
enum class BalanceLaw : uint8_t { cascade, state_feedback };
const char* to_string(BalanceLaw law);
/// The law named by to_string(law); throws std::invalid_argument naming the accepted names otherwise.
BalanceLaw parse_balance_law(const std::string& name);

/// Gains and limits; defaults were tuned on the simulated robot (docs/sim.md).
struct BalanceConfig {
  double period_s = 0.005;                ///< 200 Hz, the paper's low-level rate
  double gravity_time_constant_s = 0.5;   ///< complementary filter
  double accel_gate_mps2 = 3.0;
  double velocity_filter_s = 0.02;        ///< first-order filter of the wheel speed estimate
  /// Filter of its derivative (accelerometer compensation) when cascade_fast_lean_estimate is off.
  double accel_filter_s = 0.6;
  /// cascade: rad of lean set-point per m/s of speed error (0.12 before the fast lean estimate; 0.26
  /// rings after a stop, docs/benchmarks.md "Coming to rest after a stop").
  double velocity_kp = 0.21;
  double velocity_ki = 0.04;              ///< rad per m of integrated speed error
  double velocity_integral_limit_m = 3.0;
  double lean_setpoint_limit_rad = 0.25;
  double lean_kp = 60.0;                  ///< N m of total wheel torque per rad of lean error
  double lean_kd = 13.0;                  ///< N m s per rad of lean rate (7 before the fast estimate)
  /// cascade: the velocity kp and lean kd while the arms move or hold (the arm sequencer not idle):
  /// the former gains. With the ones above the robot fell while putting a held box back on the table.
  double arms_busy_velocity_kp = 0.12;
  double arms_busy_lean_kd = 7.0;
  double yaw_kp = 1.5;                    ///< N m of differential torque per rad/s of yaw error
  double yaw_ki = 3.0;
  double yaw_integral_limit_rad = 1.0;
  double wheel_torque_limit_nm = 12.0;    ///< per wheel
  /// Wheels that disagree with the gyro's yaw rate by more than this are slipping or lifted.
  double slip_yaw_rate_radps = 0.5;
  double max_linear_mps = 1.0;
  double max_yaw_rate_radps = 1.5;
  double linear_accel_mps2 = 0.8;         ///< set-point ramp
  double yaw_accel_radps2 = 3.0;
  double height_rate_mps = 0.15;          ///< knee set-point ramp, as hip-to-axle speed
  /// Nominal mass of a held box (the scene's box), added to the CoM model (eq. 1) at the hands while
  /// grasped.
  double payload_kg = scene::kBoxMassKg;
  /// Where that mass sits ahead of the hands' midpoint (the hands hold a box behind its centre).
  double payload_forward_m = 0.06;
  double fall_pitch_rad = 0.8;            ///< beyond this the wheels are switched off
  BalanceLaw law = BalanceLaw::cascade;
  /// state_feedback: LQR weights (Q diagonal, R) of the pendulum's cost. Selectable, not the default:
  /// it fails the push, slope and grasp tests of tests/sim (docs/benchmarks.md).
  StateFeedbackWeights state_feedback{100.0, 100.0, 400.0, 1.0, 0.1, 10.0};
  /// state_feedback: the position error's integral is kept within this (anti-windup); it holds the
  /// robot on a slope or with a CoM offset the model does not know (a held box heavier than nominal).
  double position_integral_limit_ms = 0.5;
  /// state_feedback: the position reference (the set-point speed integrated) is kept within this of
  /// the robot, so a stop that overshoots its reference's path brings the robot back by at most this.
  double position_error_limit_m = 0.02;
  /// The fast lean estimate (state_feedback, and the cascade with cascade_fast_lean_estimate): filter
  /// of the axle's acceleration and the pitch acceleration that are removed from the accelerometer
  /// (with the IMU's lever arm about the axle) before the gravity filter.
  double state_feedback_accel_filter_s = 0.02;
  /// cascade: remove the axle's acceleration filtered at state_feedback_accel_filter_s and the IMU's
  /// motion about the axle from the accelerometer (as state_feedback always does) instead of the
  /// axle's acceleration filtered at accel_filter_s, which lagged a braking lean by up to 40 %.
  bool cascade_fast_lean_estimate = true;
  /// cascade: the fast lean estimate also while the hands reach for the box and close on it (arm
  /// phases moving and closing). Off: the 0.6 s one in those phases, as before the fast estimate.
  /// A reach from a pose far off the tag's normal can strike the box; with the fast estimate the
  /// robot's reaction to the blow knocked the box off the table from 24 of 54 such poses, with the
  /// 0.6 s one from 10 of 54 (docs/sim.md, step 5).
  bool cascade_fast_lean_estimate_reaching = false;
  /// state_feedback: the yaw PI's proportional gain (yaw_ki is shared); 1.5 let the yaw rate
  /// overshoot past 0.05 rad/s after a turning stop.
  double state_feedback_yaw_kp = 3.0;
  /// state_feedback: the gains are recomputed when the pendulum's CoM distance moves by this much.
  double gain_update_com_m = 0.003;
  RobotModel model{};
  ArmMotionConfig arms{};

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// Counters of clamped or rejected input.
struct BalanceCounters {
  uint64_t ticks = 0;
  uint64_t clamped_commands = 0;
  uint64_t torque_saturations = 0;
  uint64_t slip_ticks = 0;           ///< wheel speeds inconsistent with the gyro (slip or lift)
  uint64_t bad_sensor_readings = 0;  ///< non-finite values: the tick holds the previous output
  uint64_t gain_failures = 0;        ///< state_feedback: a pose whose LQR solve failed (gains kept)
};

/// The 200 Hz low-level controller. Call update() once per period with the newest sensor reading.
class BalanceController {
 public:
  explicit BalanceController(const BalanceConfig& config);

  /// One control tick at reading.time_us; `command` are the current set-points.
  ActuatorCommand update(const SensorReading& reading, const BalancerCommand& command);

  RobotState state() const { return state_; }
  const BalanceCounters& counters() const { return counters_; }
  const ArmSequencer& arms() const { return arms_; }
  const BalanceConfig& config() const { return config_; }
  /// Estimated whole-robot CoM in the chassis frame (eq. 1) at the last tick.
  const CenterOfMass& center_of_mass_estimate() const { return com_; }
  double lean_setpoint_rad() const { return lean_setpoint_rad_; }
  /// state_feedback: the gains in use (u = -K x) and the pendulum they were computed for.
  const StateFeedbackGains& state_feedback_gains() const { return gains_; }
  const PendulumModel& gains_pendulum() const { return gains_pendulum_; }
  uint64_t gain_updates() const { return gain_updates_; }

 private:
  BalanceConfig config_;
  GravityFilter gravity_;
  ArmSequencer arms_;
  RobotState state_{};
  BalanceCounters counters_{};
  CenterOfMass com_{};
  ActuatorCommand last_output_{};
  bool started_ = false;
  int64_t last_time_us_ = 0;
  std::array<double, 2> last_wheel_angle_rad_{};
  double velocity_filtered_mps_ = 0.0;
  double forward_accel_mps2_ = 0.0;
  double velocity_integral_m_ = 0.0;
  double yaw_integral_rad_ = 0.0;
  double linear_setpoint_mps_ = 0.0;
  double yaw_setpoint_radps_ = 0.0;
  double knee_setpoint_rad_ = 0.0;
  double lean_setpoint_rad_ = 0.0;
  ArmAction last_arm_action_ = ArmAction::none;
  double fast_accel_mps2_ = 0.0;
  double pitch_accel_radps2_ = 0.0;
  double last_pitch_rate_radps_ = 0.0;
  double position_error_m_ = 0.0;  ///< robot minus reference position, within the limit
  StateFeedbackGains gains_ = StateFeedbackGains::Zero();
  double position_integral_ms_ = 0.0;  ///< integral of the position error, within the limit
  PendulumModel gains_pendulum_{};
  uint64_t gain_updates_ = 0;
};

}  // namespace fogbot::sim
