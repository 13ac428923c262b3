#include "sim/balance_law.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>

namespace fogbot::sim {
namespace {

constexpr double kGravity = 9.81;

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("BalanceConfig: " + message);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

double ramp_towards(double current, double target, double max_step) {
  return current + std::clamp(target - current, -max_step, max_step);
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

const char* to_string(ArmAction action) {
  switch (action) {
    case ArmAction::none: return "none";
    case ArmAction::grasp: return "grasp";
    case ArmAction::release: return "release";
    case ArmAction::clap: return "clap";
    case ArmAction::disco: return "disco";
  }
  return "?";
}

const char* to_string(BalanceLaw law) {
  switch (law) {
    case BalanceLaw::cascade: return "cascade";
    case BalanceLaw::state_feedback: return "state_feedback";
  }
  return "?";
}

BalanceLaw parse_balance_law(const std::string& name) {
  for (const BalanceLaw law : {BalanceLaw::cascade, BalanceLaw::state_feedback}) {
    if (name == to_string(law)) return law;
  }
  throw std::invalid_argument("balance law must be cascade or state_feedback, not '" + name + "'");
}

const char* to_string(ArmPhase phase) {
  switch (phase) {
    case ArmPhase::idle: return "idle";
    case ArmPhase::moving: return "moving";
    case ArmPhase::closing: return "closing";
    case ArmPhase::lifting: return "lifting";
    case ArmPhase::holding: return "holding";
    case ArmPhase::releasing: return "releasing";
    case ArmPhase::failed: return "failed";
    case ArmPhase::preset: return "preset";
  }
  return "?";
}

double lean_angle_eq3(const Eigen::Vector3d& pendulum_m, const Eigen::Vector3d& up) {
  const double norms = pendulum_m.norm() * up.norm();
  if (norms <= 0.0) return 0.0;
  return std::acos(std::clamp(pendulum_m.dot(up) / norms, -1.0, 1.0));
}

double signed_lean_rad(const Eigen::Vector3d& pendulum_m, const Eigen::Vector3d& up) {
  const double up_norm = up.norm();
  if (up_norm <= 0.0) return 0.0;
  const Eigen::Vector3d u = up / up_norm;
  // Horizontal forward direction: the chassis x axis with its vertical part removed.
  Eigen::Vector3d forward = Eigen::Vector3d::UnitX() - u.x() * u;
  const double forward_norm = forward.norm();
  if (forward_norm < 1e-9) return 0.0;
  forward /= forward_norm;
  return std::atan2(pendulum_m.dot(forward), pendulum_m.dot(u));
}

GravityFilter::GravityFilter(double time_constant_s, double accel_gate_mps2)
    : time_constant_s_(time_constant_s), accel_gate_mps2_(accel_gate_mps2) {
  if (!positive(time_constant_s_)) {
    throw std::invalid_argument("GravityFilter: time_constant_s must be positive");
  }
  if (!positive(accel_gate_mps2_)) {
    throw std::invalid_argument("GravityFilter: accel_gate_mps2 must be positive");
  }
}

void GravityFilter::update(const Eigen::Vector3d& accel_mps2, const Eigen::Vector3d& gyro_radps,
                           double dt_s) {
  const double accel_norm = accel_mps2.norm();
  const bool accel_usable = accel_norm > 1e-6 && std::abs(accel_norm - kGravity) < accel_gate_mps2_;
  if (!initialised_) {
    if (!accel_usable) {
      ++gated_samples_;
      return;
    }
    up_ = accel_mps2 / accel_norm;
    initialised_ = true;
    return;
  }
  // A world-fixed vector seen from the rotating chassis: d(up)/dt = -omega x up.
  up_ -= dt_s * gyro_radps.cross(up_);
  if (accel_usable) {
    const double k = dt_s / (time_constant_s_ + dt_s);
    up_ = (1.0 - k) * up_ + k * (accel_mps2 / accel_norm);
  } else {
    ++gated_samples_;
  }
  up_.normalize();
}

void BalanceConfig::validate() const {
  require(positive(period_s) && period_s <= 0.05, "period_s must be in (0, 0.05]");
  require(positive(gravity_time_constant_s), "gravity_time_constant_s must be positive");
  require(positive(accel_gate_mps2), "accel_gate_mps2 must be positive");
  require(positive(velocity_filter_s), "velocity_filter_s must be positive");
  require(positive(accel_filter_s), "accel_filter_s must be positive");
  require(non_negative(velocity_kp) && non_negative(velocity_ki), "velocity gains must be >= 0");
  require(positive(velocity_integral_limit_m), "velocity_integral_limit_m must be positive");
  require(positive(lean_setpoint_limit_rad) && lean_setpoint_limit_rad < 0.6,
          "lean_setpoint_limit_rad must be in (0, 0.6)");
  require(positive(lean_kp), "lean_kp must be positive");
  require(non_negative(lean_kd), "lean_kd must be >= 0");
  require(non_negative(arms_busy_velocity_kp), "arms_busy_velocity_kp must be >= 0");
  require(non_negative(arms_busy_lean_kd), "arms_busy_lean_kd must be >= 0");
  require(non_negative(yaw_kp) && non_negative(yaw_ki), "yaw gains must be >= 0");
  require(positive(yaw_integral_limit_rad), "yaw_integral_limit_rad must be positive");
  require(positive(wheel_torque_limit_nm), "wheel_torque_limit_nm must be positive");
  require(positive(slip_yaw_rate_radps), "slip_yaw_rate_radps must be positive");
  require(std::isfinite(payload_kg) && payload_kg >= 0.0 && payload_kg <= 10.0,
          "payload_kg must be in [0, 10]");
  require(std::isfinite(payload_forward_m) && std::abs(payload_forward_m) <= 0.5,
          "payload_forward_m must be in [-0.5, 0.5]");
  require(positive(max_linear_mps) && positive(max_yaw_rate_radps), "speed limits must be positive");
  require(positive(linear_accel_mps2) && positive(yaw_accel_radps2) && positive(height_rate_mps),
          "ramp rates must be positive");
  require(positive(fall_pitch_rad) && fall_pitch_rad < std::numbers::pi / 2.0,
          "fall_pitch_rad must be in (0, pi/2)");
  require(positive(model.wheel_radius_m) && positive(model.wheelbase_m), "wheel geometry");
  require(positive(model.thigh_length_m) && positive(model.shin_length_m) &&
              std::abs(model.thigh_length_m - model.shin_length_m) < 1e-9,
          "leg links must be positive and equal (level-hip rule)");
  require(model.knee_min_rad > 0.0 && model.knee_max_rad < std::numbers::pi &&
              model.knee_min_rad < model.knee_max_rad,
          "knee range must satisfy 0 < min < max < pi");
  require(positive(model.chassis_mass_kg) && positive(model.thigh_mass_kg) &&
              positive(model.shin_mass_kg) && positive(model.wheel_mass_kg) &&
              positive(model.arm_mass_kg),
          "masses must be positive");
  require(law == BalanceLaw::cascade || law == BalanceLaw::state_feedback, "law must be cascade or state_feedback");
  require(non_negative(state_feedback.position) && non_negative(state_feedback.velocity) &&
              non_negative(state_feedback.lean) && non_negative(state_feedback.lean_rate),
          "state_feedback weights must be >= 0");
  require(positive(state_feedback.torque), "state_feedback.torque must be positive");
  require(non_negative(state_feedback.position_integral), "state_feedback.position_integral must be >= 0");
  require(positive(position_integral_limit_ms), "position_integral_limit_ms must be positive");
  require(positive(position_error_limit_m) && position_error_limit_m <= 1.0,
          "position_error_limit_m must be in (0, 1]");
  require(positive(gain_update_com_m), "gain_update_com_m must be positive");
  require(positive(state_feedback_accel_filter_s), "state_feedback_accel_filter_s must be positive");
  require(non_negative(state_feedback_yaw_kp), "state_feedback_yaw_kp must be >= 0");
  arms.validate();
}

BalanceController::BalanceController(const BalanceConfig& config)
    : config_(config),
      gravity_(config_.gravity_time_constant_s, config_.accel_gate_mps2),
      arms_(config_.arms) {
  config_.validate();
  knee_setpoint_rad_ = config_.model.knee_for_height_rad(BalancerCommand{}.height_m);
  if (config_.law == BalanceLaw::state_feedback) {
    // Gains for the nominal standing pose now, so weights without a stabilising solution are refused
    // here (std::invalid_argument) rather than at the first tick.
    JointAngles nominal;
    nominal.knee_rad = knee_setpoint_rad_;
    nominal.hip_rad = RobotModel::level_hip_rad(knee_setpoint_rad_);
    gains_pendulum_ = pendulum_model(config_.model, nominal, 0.0, Eigen::Vector3d::Zero());
    try {
      gains_ = pendulum_lqr_gains(gains_pendulum_, config_.state_feedback, config_.period_s);
    } catch (const std::exception& e) {
      throw std::invalid_argument(std::string("BalanceConfig: state_feedback weights: ") + e.what());
    }
    ++gain_updates_;
  }
}

ActuatorCommand BalanceController::update(const SensorReading& reading,
                                          const BalancerCommand& command) {
  ++counters_.ticks;
  const auto& j = reading.joints;
  const bool sane = finite(reading.accel_mps2) && finite(reading.gyro_radps) &&
                    std::isfinite(j.hip_rad) && std::isfinite(j.knee_rad) &&
                    std::isfinite(reading.wheel_angle_rad[0]) &&
                    std::isfinite(reading.wheel_angle_rad[1]) &&
                    std::isfinite(reading.wheel_rate_radps[0]) &&
                    std::isfinite(reading.wheel_rate_radps[1]) &&
                    std::isfinite(j.arms[0].pitch_rad) && std::isfinite(j.arms[0].yaw_rad) &&
                    std::isfinite(j.arms[1].pitch_rad) && std::isfinite(j.arms[1].yaw_rad) &&
                    std::isfinite(command.linear_mps) && std::isfinite(command.yaw_rate_radps) &&
                    std::isfinite(command.height_m);
  if (!sane) {
    ++counters_.bad_sensor_readings;
    return last_output_;
  }
  double dt_s = config_.period_s;
  if (started_) {
    dt_s = std::clamp(static_cast<double>(reading.time_us - last_time_us_) * 1e-6, 1e-4, 0.05);
  } else {
    last_wheel_angle_rad_ = reading.wheel_angle_rad;
    knee_setpoint_rad_ = j.knee_rad;
  }
  last_time_us_ = reading.time_us;
  const RobotModel& model = config_.model;

  // Eq. (1): CoM from forward kinematics; eq. (2): pendulum; eq. (3): lean (signed).
  com_ = center_of_mass(model, j);
  const bool payload = arms_.box_grasped() && config_.payload_kg > 0.0;
  Eigen::Vector3d hands = Eigen::Vector3d::Zero();
  if (payload) {
    // A held box is part of the pendulum: a nominal mass at the midpoint between the hands.
    hands = 0.5 * (arm_points(model, Side::left, j.arms[0]).hand_m +
                   arm_points(model, Side::right, j.arms[1]).hand_m) +
            Eigen::Vector3d(config_.payload_forward_m, 0.0, 0.0);
    const double total = com_.mass_kg + config_.payload_kg;
    com_.com_m = (com_.mass_kg * com_.com_m + config_.payload_kg * hands) / total;
    com_.mass_kg = total;
  }
  // Gravity direction (up, chassis frame) from accelerometer + gyro. The accelerometer also feels
  // the robot's own acceleration (a forward lean makes it accelerate by about g psi, which would
  // otherwise pull the "up" estimate forward and hide the lean), so the acceleration known from the
  // wheels, forward and centripetal, is removed first.
  {
    const Eigen::Vector3d& up_prev = gravity_.up();
    Eigen::Vector3d forward = Eigen::Vector3d::UnitX() - up_prev.x() * up_prev;
    if (forward.norm() > 1e-6) forward.normalize();
    const Eigen::Vector3d left = up_prev.cross(forward);
    Eigen::Vector3d own_accel = forward_accel_mps2_ * forward +
                                velocity_filtered_mps_ * state_.yaw_rate_radps * left;
    // While the hands reach for the box and close on it the cascade takes the 0.6 s estimate unless
    // configured otherwise (the pitch acceleration's filter runs on, so the switch back is smooth).
    const bool reaching = arms_.phase() == ArmPhase::moving || arms_.phase() == ArmPhase::closing;
    const bool fast_configured =
        config_.law == BalanceLaw::state_feedback || config_.cascade_fast_lean_estimate;
    const bool fast_estimate =
        config_.law == BalanceLaw::state_feedback ||
        (config_.cascade_fast_lean_estimate &&
         (!reaching || config_.cascade_fast_lean_estimate_reaching));
    if (fast_configured) {
      // The IMU (at the chassis origin) is not at the axle: it also feels the pitch's tangential
      // and centripetal acceleration about the axle, r = IMU - axle. With that term the axle's
      // acceleration can be taken fast (the 0.6 s filter above lags a braking lean by tenths of a
      // second, and the lean estimate with it, by up to 40 % of the lean).
      const double q = reading.gyro_radps.y();
      if (started_) {
        const double beta = dt_s / (config_.state_feedback_accel_filter_s + dt_s);
        pitch_accel_radps2_ += beta * ((q - last_pitch_rate_radps_) / dt_s - pitch_accel_radps2_);
      }
      last_pitch_rate_radps_ = q;
      if (fast_estimate) {
        const Eigen::Vector3d r = -com_.axle_mid_m;
        own_accel = fast_accel_mps2_ * forward + velocity_filtered_mps_ * state_.yaw_rate_radps * left +
                    pitch_accel_radps2_ * Eigen::Vector3d(r.z(), 0.0, -r.x()) - q * q * r;
      }
    }
    gravity_.update(reading.accel_mps2 - own_accel, reading.gyro_radps, dt_s);
  }
  const Eigen::Vector3d& up = gravity_.up();

  const Eigen::Vector3d pendulum = com_.com_m - com_.axle_mid_m;
  const double lean = signed_lean_rad(pendulum, up);
  const double pitch = std::atan2(-up.x(), up.z());  // nose down tilts "up" towards -x
  const double pitch_rate = reading.gyro_radps.y();
  const double yaw_rate = reading.gyro_radps.dot(up);

  // Forward speed of the axle: wheel rate over ground = encoder rate + chassis pitch rate. A wheel
  // that slips or lifts (a sideways push rolls the robot onto one wheel) spins up freely; the two
  // wheels then disagree with the gyro's yaw rate, and the speed comes from the slower wheel alone.
  const double half_track = 0.5 * model.wheelbase_m;
  const double left_mps = model.wheel_radius_m * (reading.wheel_rate_radps[0] + pitch_rate);
  const double right_mps = model.wheel_radius_m * (reading.wheel_rate_radps[1] + pitch_rate);
  const double encoder_yaw_rate = (right_mps - left_mps) / model.wheelbase_m;
  double speed = 0.5 * (left_mps + right_mps);
  const bool slipping = std::abs(encoder_yaw_rate - yaw_rate) > config_.slip_yaw_rate_radps;
  if (slipping) {
    ++counters_.slip_ticks;
    speed = std::abs(left_mps) < std::abs(right_mps) ? left_mps + half_track * yaw_rate
                                                     : right_mps - half_track * yaw_rate;
  }
  const double alpha = dt_s / (config_.velocity_filter_s + dt_s);
  const double previous_velocity = velocity_filtered_mps_;
  velocity_filtered_mps_ += alpha * (speed - velocity_filtered_mps_);
  const double accel_alpha = dt_s / (config_.accel_filter_s + dt_s);
  forward_accel_mps2_ += accel_alpha * ((velocity_filtered_mps_ - previous_velocity) / dt_s - forward_accel_mps2_);
  const double fast_alpha = dt_s / (config_.state_feedback_accel_filter_s + dt_s);
  fast_accel_mps2_ += fast_alpha * ((velocity_filtered_mps_ - previous_velocity) / dt_s - fast_accel_mps2_);

  // Odometry from encoder increments (pitch cancels in the wheel difference; the mean needs it).
  const double d_left = reading.wheel_angle_rad[0] - last_wheel_angle_rad_[0];
  const double d_right = reading.wheel_angle_rad[1] - last_wheel_angle_rad_[1];
  last_wheel_angle_rad_ = reading.wheel_angle_rad;
  double distance = model.wheel_radius_m * (0.5 * (d_left + d_right) + pitch_rate * dt_s);
  double d_heading = model.wheel_radius_m * (d_right - d_left) / model.wheelbase_m;
  if (slipping) {
    distance = speed * dt_s;
    d_heading = yaw_rate * dt_s;
  }
  const double mid_heading = state_.odom_heading_rad + 0.5 * d_heading;
  state_.odom_x_m += distance * std::cos(mid_heading);
  state_.odom_y_m += distance * std::sin(mid_heading);
  state_.odom_heading_rad += d_heading;

  // Set-points: clamp, then ramp.
  const double linear_cmd =
      std::clamp(command.linear_mps, -config_.max_linear_mps, config_.max_linear_mps);
  const double yaw_cmd = std::clamp(command.yaw_rate_radps, -config_.max_yaw_rate_radps,
                                    config_.max_yaw_rate_radps);
  const double height_cmd =
      std::clamp(command.height_m, model.min_height_m(), model.max_height_m());
  if (linear_cmd != command.linear_mps || yaw_cmd != command.yaw_rate_radps ||
      height_cmd != command.height_m) {
    ++counters_.clamped_commands;
  }
  linear_setpoint_mps_ =
      ramp_towards(linear_setpoint_mps_, linear_cmd, config_.linear_accel_mps2 * dt_s);
  yaw_setpoint_radps_ = ramp_towards(yaw_setpoint_radps_, yaw_cmd, config_.yaw_accel_radps2 * dt_s);

  const bool fallen = std::abs(pitch) > config_.fall_pitch_rad || state_.fallen;
  ActuatorCommand out;
  // Where the robot is against the set-point speed's path, kept within the limit (the reference is
  // dragged along beyond it).
  const double unclamped_position_error = position_error_m_ + distance - linear_setpoint_mps_ * dt_s;
  position_error_m_ = std::clamp(unclamped_position_error, -config_.position_error_limit_m,
                                 config_.position_error_limit_m);
  const bool position_error_clamped = position_error_m_ != unclamped_position_error;
  if (!fallen) {
    const double speed_error = linear_setpoint_mps_ - velocity_filtered_mps_;
    double effort = 0.0;
    if (config_.law == BalanceLaw::state_feedback) {
      // The linearised pendulum for the current CoM (knees, arms, a held box): new gains when it has
      // moved. A failed solve keeps the previous gains (and is counted).
      const PendulumModel linear =
          pendulum_model(model, j, payload ? config_.payload_kg : 0.0, hands);
      if (std::abs(linear.com_distance_m - gains_pendulum_.com_distance_m) > config_.gain_update_com_m ||
          std::abs(linear.body_mass_kg - gains_pendulum_.body_mass_kg) > 0.05) {
        try {
          gains_ = pendulum_lqr_gains(linear, config_.state_feedback, config_.period_s);
          ++gain_updates_;
        } catch (const std::exception&) {
          ++counters_.gain_failures;
        }
        gains_pendulum_ = linear;  // not retried every tick for the same pose
      }
      // u = -K x, x = (position error, speed error, lean, lean rate, position error integral) about
      // the set-point's path.
      // The integral takes what stays (a slope, a CoM the model misses), not a stop's transient: it
      // integrates only while the position error is within its limit (conditional anti-windup).
      if (!position_error_clamped) {
        position_integral_ms_ = std::clamp(position_integral_ms_ + position_error_m_ * dt_s,
                                           -config_.position_integral_limit_ms,
                                           config_.position_integral_limit_ms);
      }
      Eigen::Matrix<double, 5, 1> x;
      x << position_error_m_, -speed_error, lean, pitch_rate, position_integral_ms_;
      effort = -(gains_ * x).value();
      lean_setpoint_rad_ = 0.0;
    } else {
      // Velocity PID -> lean set-point (leaning forward accelerates forward).
      velocity_integral_m_ = std::clamp(velocity_integral_m_ + speed_error * dt_s,
                                        -config_.velocity_integral_limit_m,
                                        config_.velocity_integral_limit_m);
      const bool arms_busy = arms_.phase() != ArmPhase::idle;
      const double velocity_kp = arms_busy ? config_.arms_busy_velocity_kp : config_.velocity_kp;
      const double lean_kd = arms_busy ? config_.arms_busy_lean_kd : config_.lean_kd;
      lean_setpoint_rad_ =
          std::clamp(velocity_kp * speed_error + config_.velocity_ki * velocity_integral_m_,
                     -config_.lean_setpoint_limit_rad, config_.lean_setpoint_limit_rad);
      // Lean PD -> wheel effort (a torque in the direction of falling).
      effort = config_.lean_kp * (lean - lean_setpoint_rad_) + lean_kd * pitch_rate;
    }
    // Yaw PI -> differential torque.
    const double yaw_error = yaw_setpoint_radps_ - yaw_rate;
    yaw_integral_rad_ = std::clamp(yaw_integral_rad_ + yaw_error * dt_s,
                                   -config_.yaw_integral_limit_rad, config_.yaw_integral_limit_rad);
    const double yaw_kp =
        config_.law == BalanceLaw::state_feedback ? config_.state_feedback_yaw_kp : config_.yaw_kp;
    const double differential = yaw_kp * yaw_error + config_.yaw_ki * yaw_integral_rad_;
    const double limit = config_.wheel_torque_limit_nm;
    const double left = 0.5 * effort - differential;
    const double right = 0.5 * effort + differential;
    if (std::abs(left) > limit || std::abs(right) > limit) ++counters_.torque_saturations;
    out.wheel_torque_nm = {std::clamp(left, -limit, limit), std::clamp(right, -limit, limit)};
  }
  state_.fallen = fallen;

  // Height by the knees (ramped), hips keep the body level.
  const double knee_cmd = model.knee_for_height_rad(height_cmd);
  const double knee_step =
      config_.height_rate_mps * dt_s /
      std::max(0.05, 0.5 * (model.thigh_length_m + model.shin_length_m) *
                         std::sin(std::max(knee_setpoint_rad_, 0.3) / 2.0));
  knee_setpoint_rad_ = ramp_towards(knee_setpoint_rad_, knee_cmd, knee_step);
  out.knee_target_rad = knee_setpoint_rad_;
  out.hip_target_rad = RobotModel::level_hip_rad(knee_setpoint_rad_);

  // Arms: an action starts on a change of the commanded action.
  if (command.arm != last_arm_action_) {
    if (command.arm != ArmAction::none) arms_.start(command.arm, reading.time_us, j.arms);
    last_arm_action_ = command.arm;
  }
  out.arm_targets = arms_.update(reading.time_us, j.arms);

  started_ = true;
  state_.time_us = reading.time_us;
  state_.linear_mps = velocity_filtered_mps_;
  state_.yaw_rate_radps = yaw_rate;
  state_.height_m = model.leg_height_m(j.knee_rad);
  state_.lean_rad = lean;
  state_.pitch_rad = pitch;
  state_.arm = arms_.phase();
  state_.box_grasped = arms_.box_grasped();
  last_output_ = out;
  return out;
}

}  // namespace fogbot::sim
