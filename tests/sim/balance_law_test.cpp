#include "sim/balance_law.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

namespace fogbot::sim {
namespace {

constexpr double kG = 9.81;

TEST(LeanAngle, EquationThreeHandComputed) {
  // L = (0.1, 0, 0.4), G = up = (0, 0, 1): psi = acos(0.4 / sqrt(0.17)) = atan(0.25) = 0.244979.
  EXPECT_NEAR(lean_angle_eq3({0.1, 0.0, 0.4}, {0.0, 0.0, 1.0}), 0.244979, 1e-6);
  EXPECT_NEAR(signed_lean_rad({0.1, 0.0, 0.4}, {0.0, 0.0, 1.0}), 0.244979, 1e-6);
  // CoM behind the axle: the signed lean is negative, eq. (3) gives the same magnitude.
  EXPECT_NEAR(signed_lean_rad({-0.1, 0.0, 0.4}, {0.0, 0.0, 1.0}), -0.244979, 1e-6);
  EXPECT_NEAR(lean_angle_eq3({-0.1, 0.0, 0.4}, {0.0, 0.0, 5.0}), 0.244979, 1e-6);
  // Degenerate vectors give 0, not NaN.
  EXPECT_EQ(lean_angle_eq3(Eigen::Vector3d::Zero(), {0.0, 0.0, 1.0}), 0.0);
  EXPECT_EQ(signed_lean_rad({0.0, 0.0, 0.4}, Eigen::Vector3d::Zero()), 0.0);
}

TEST(LeanAngle, ChassisPitchedForward) {
  // Chassis pitched nose-down by 0.1 rad: up in the chassis frame is (-sin 0.1, 0, cos 0.1). A
  // pendulum along the chassis z axis then leans forward by exactly 0.1 rad.
  const Eigen::Vector3d up(-std::sin(0.1), 0.0, std::cos(0.1));
  EXPECT_NEAR(signed_lean_rad({0.0, 0.0, 0.4}, up), 0.1, 1e-9);
  EXPECT_NEAR(lean_angle_eq3({0.0, 0.0, 0.4}, up), 0.1, 1e-9);
}

TEST(GravityFilter, ConvergesToStaticTilt) {
  GravityFilter filter(0.5, 3.0);
  const Eigen::Vector3d level(0.0, 0.0, kG);
  filter.update(level, Eigen::Vector3d::Zero(), 0.005);
  ASSERT_TRUE(filter.initialised());
  EXPECT_NEAR(filter.up().z(), 1.0, 1e-12);
  // Step to a 0.2 rad tilt: after 5 time constants (2.5 s = 500 samples) the error is below
  // e^-5 = 0.7 % of the 0.2 rad step, i.e. below 0.0014 rad.
  const Eigen::Vector3d tilted(-kG * std::sin(0.2), 0.0, kG * std::cos(0.2));
  for (int i = 0; i < 500; ++i) filter.update(tilted, Eigen::Vector3d::Zero(), 0.005);
  const double pitch = std::atan2(-filter.up().x(), filter.up().z());
  EXPECT_NEAR(pitch, 0.2, 0.0014);
  EXPECT_GT(std::abs(pitch - 0.2), 1e-6);  // still converging (first order, not a jump)
}

TEST(GravityFilter, GyroPropagatesWhenAccelerometerIsGated) {
  GravityFilter filter(0.5, 3.0);
  filter.update({0.0, 0.0, kG}, Eigen::Vector3d::Zero(), 0.005);
  // |a| = 20 m/s^2 is 10 m/s^2 from g, beyond the 3 m/s^2 gate: only the gyro counts. Pitching
  // nose-down at 0.1 rad/s for 1 s (200 samples) gives a pitch of 0.1 rad.
  for (int i = 0; i < 200; ++i) filter.update({0.0, 0.0, 20.0}, {0.0, 0.1, 0.0}, 0.005);
  EXPECT_NEAR(std::atan2(-filter.up().x(), filter.up().z()), 0.1, 1e-3);
  EXPECT_EQ(filter.gated_samples(), 200u);
}

TEST(GravityFilter, RejectsBadConfig) {
  EXPECT_THROW(GravityFilter(0.0, 3.0), std::invalid_argument);
  EXPECT_THROW(GravityFilter(0.5, -1.0), std::invalid_argument);
}

TEST(BalanceConfig, RejectsBadValues) {
  BalanceConfig config;
  EXPECT_NO_THROW(config.validate());
  config.period_s = 0.0;
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = BalanceConfig{};
  config.lean_kp = -1.0;
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = BalanceConfig{};
  config.arms_busy_lean_kd = -7.0;
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = BalanceConfig{};
  config.arms_busy_velocity_kp = std::numeric_limits<double>::infinity();
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = BalanceConfig{};
  config.model.knee_min_rad = 2.8;  // above knee_max_rad
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = BalanceConfig{};
  config.model.shin_length_m = 0.3;  // the level-hip rule needs equal links
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = BalanceConfig{};
  config.arms.closed_yaw_rad = 0.5;  // closing outwards
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = BalanceConfig{};
  config.wheel_torque_limit_nm = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
}

/// A reading of the robot standing with the chassis pitched by pitch_rad, arms straight forward.
SensorReading reading_at(int64_t time_us, double pitch_rad) {
  SensorReading r;
  r.time_us = time_us;
  r.joints.knee_rad = 1.65;
  r.joints.hip_rad = RobotModel::level_hip_rad(1.65);
  r.joints.arms = {ArmAngles{-1.0, 0.15}, ArmAngles{-1.0, 0.15}};
  r.accel_mps2 = {-kG * std::sin(pitch_rad), 0.0, kG * std::cos(pitch_rad)};
  return r;
}

BalanceConfig law(BalanceLaw l) {
  BalanceConfig config;
  config.law = l;
  return config;
}

TEST(BalanceController, LeaningForwardDrivesWheelsForward) {
  BalanceController controller{law(BalanceLaw::cascade)};
  // At 0.15 rad forward lean the lean PD asks for about lean_kp * 0.15 = 9 N m in total, split
  // over the wheels, both positive (rolling forward under the falling CoM).
  ActuatorCommand out = controller.update(reading_at(0, 0.15), BalancerCommand{});
  EXPECT_GT(out.wheel_torque_nm[0], 2.0);
  EXPECT_NEAR(out.wheel_torque_nm[0], out.wheel_torque_nm[1], 1e-9);
  EXPECT_GT(controller.state().lean_rad, 0.1);
  EXPECT_NEAR(controller.state().pitch_rad, 0.15, 1e-9);
  BalanceController other{law(BalanceLaw::cascade)};
  out = other.update(reading_at(0, -0.15), BalancerCommand{});
  EXPECT_LT(out.wheel_torque_nm[0], -2.0);
}

TEST(BalanceLaw, NamesParseBackAndABadNameIsRefusedWithTheChoices) {
  for (const BalanceLaw l : {BalanceLaw::cascade, BalanceLaw::state_feedback}) {
    EXPECT_EQ(parse_balance_law(to_string(l)), l);
  }
  EXPECT_EQ(BalanceConfig{}.law, BalanceLaw::cascade);
  for (const char* bad : {"", "lqr", "Cascade", "state-feedback"}) {
    try {
      parse_balance_law(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), "balance law must be cascade or state_feedback, not '" + std::string(bad) + "'");
    }
  }
}

TEST(BalanceController, CascadeTakesItsArmsBusyGainsOnceAnArmActionRuns) {
  // Two controllers see the same readings; one is told to grasp on the first tick, so on the second
  // its arm sequencer is busy. Upright, the wheels not turning over the ground (wheel rate = -pitch
  // rate): no speed error, so the torques differ only by the lean kd times the pitch rate (both on
  // the fast lean estimate: by default the reach takes the 0.6 s one, tested below).
  BalanceConfig config = law(BalanceLaw::cascade);
  config.cascade_fast_lean_estimate_reaching = true;
  ASSERT_NE(config.arms_busy_lean_kd, config.lean_kd);
  BalanceController idle{config}, busy{config};
  BalancerCommand grasp;
  grasp.arm = ArmAction::grasp;
  idle.update(reading_at(0, 0.0), BalancerCommand{});
  busy.update(reading_at(0, 0.0), grasp);
  EXPECT_EQ(idle.arms().phase(), ArmPhase::idle);
  EXPECT_NE(busy.arms().phase(), ArmPhase::idle);
  SensorReading r = reading_at(5000, 0.0);
  r.gyro_radps.y() = 0.5;
  r.wheel_rate_radps = {-0.5, -0.5};
  const ActuatorCommand a = idle.update(r, BalancerCommand{});
  const ActuatorCommand b = busy.update(r, grasp);
  EXPECT_EQ(idle.lean_setpoint_rad(), busy.lean_setpoint_rad());
  EXPECT_NEAR((b.wheel_torque_nm[0] + b.wheel_torque_nm[1]) - (a.wheel_torque_nm[0] + a.wheel_torque_nm[1]),
              (config.arms_busy_lean_kd - config.lean_kd) * 0.5, 1e-9);
}

TEST(BalanceController, CascadeTakesTheSlowLeanEstimateWhileTheHandsReachAndClose) {
  // Three cascades see the same readings of a robot speeding up with the chassis pitching; all are
  // told to grasp on the first tick, so from the second on their hands reach (ArmPhase::moving).
  // The default takes the 0.6 s estimate then: its lean equals, to the bit, that of a cascade with
  // the fast estimate off. One with the fast estimate also while reaching differs.
  BalanceConfig slow_config = law(BalanceLaw::cascade);
  slow_config.cascade_fast_lean_estimate = false;
  BalanceConfig fast_config = law(BalanceLaw::cascade);
  fast_config.cascade_fast_lean_estimate_reaching = true;
  ASSERT_TRUE(BalanceConfig{}.cascade_fast_lean_estimate);
  ASSERT_FALSE(BalanceConfig{}.cascade_fast_lean_estimate_reaching);
  BalanceController by_default{law(BalanceLaw::cascade)}, slow{slow_config}, fast{fast_config};
  BalancerCommand grasp;
  grasp.arm = ArmAction::grasp;
  double largest_difference = 0.0;
  for (int k = 0; k < 60; ++k) {
    SensorReading r = reading_at(k * 5000, 0.0);
    r.wheel_rate_radps = {0.1 * k, 0.1 * k};  // 0.1 rad/s per 5 ms: 2 m/s^2 at the 0.10 m wheel
    if (k > 0) r.gyro_radps.y() = 0.3;
    by_default.update(r, grasp);
    slow.update(r, grasp);
    fast.update(r, grasp);
    EXPECT_EQ(by_default.state().lean_rad, slow.state().lean_rad) << "tick " << k;
    largest_difference = std::max(largest_difference, std::abs(fast.state().lean_rad - slow.state().lean_rad));
  }
  EXPECT_EQ(by_default.arms().phase(), ArmPhase::moving);
  EXPECT_GT(largest_difference, 1e-3);
}

TEST(BalanceController, StateFeedbackTorqueIsMinusGainsTimesState) {
  BalanceController controller{law(BalanceLaw::state_feedback)};
  // Gains for the nominal pose from the start; at rest and upright (no position or speed error yet)
  // the torque is -K_lean * lean on the first tick (lean rate 0), split over the wheels.
  const StateFeedbackGains k = controller.state_feedback_gains();
  EXPECT_EQ(controller.gain_updates(), 1u);
  EXPECT_LT(k(2), -50.0);  // the lean gain: a forward lean asks for a forward torque
  const ActuatorCommand out = controller.update(reading_at(0, 0.02), BalancerCommand{});
  const double lean = controller.state().lean_rad;
  EXPECT_GT(lean, 0.0);
  const StateFeedbackGains used = controller.state_feedback_gains();
  EXPECT_NEAR(out.wheel_torque_nm[0] + out.wheel_torque_nm[1], -used(2) * lean, 1e-9);
  EXPECT_GT(out.wheel_torque_nm[0], 0.0);
  EXPECT_EQ(controller.lean_setpoint_rad(), 0.0);
}

TEST(BalanceController, StateFeedbackGainsFollowTheKnees) {
  BalanceController controller{law(BalanceLaw::state_feedback)};
  controller.update(reading_at(0, 0.0), BalancerCommand{});
  const uint64_t updates = controller.gain_updates();
  const double l_standing = controller.gains_pendulum().com_distance_m;
  const StateFeedbackGains k_standing = controller.state_feedback_gains();
  // The knees bend to 2.4 rad: the CoM drops, the gains are recomputed for it.
  SensorReading low = reading_at(5000, 0.0);
  low.joints.knee_rad = 2.4;
  low.joints.hip_rad = RobotModel::level_hip_rad(2.4);
  controller.update(low, BalancerCommand{});
  EXPECT_GT(controller.gain_updates(), updates);
  EXPECT_LT(controller.gains_pendulum().com_distance_m, l_standing - 0.1);
  EXPECT_GT((controller.state_feedback_gains() - k_standing).norm(), 1.0);
  // The same pose again: no new solve.
  const uint64_t after = controller.gain_updates();
  low.time_us = 10000;
  controller.update(low, BalancerCommand{});
  EXPECT_EQ(controller.gain_updates(), after);
}

TEST(BalanceController, StateFeedbackRejectsBadWeights) {
  BalanceConfig config = law(BalanceLaw::state_feedback);
  config.state_feedback.torque = 0.0;
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = law(BalanceLaw::state_feedback);
  config.state_feedback.lean = -1.0;
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = law(BalanceLaw::state_feedback);
  config.position_error_limit_m = 0.0;
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  config = law(BalanceLaw::state_feedback);
  config.law = static_cast<BalanceLaw>(7);
  EXPECT_THROW(BalanceController{config}, std::invalid_argument);
  EXPECT_STREQ(to_string(BalanceLaw::state_feedback), "state_feedback");
  EXPECT_STREQ(to_string(BalanceLaw::cascade), "cascade");
}

TEST(BalanceController, FallenRobotSwitchesWheelsOff) {
  BalanceController controller{BalanceConfig{}};
  // 1.0 rad is beyond fall_pitch_rad = 0.8: no torque, and it stays off.
  ActuatorCommand out = controller.update(reading_at(0, 1.0), BalancerCommand{});
  EXPECT_TRUE(controller.state().fallen);
  EXPECT_EQ(out.wheel_torque_nm[0], 0.0);
  EXPECT_EQ(out.wheel_torque_nm[1], 0.0);
  out = controller.update(reading_at(5000, 0.0), BalancerCommand{});
  EXPECT_TRUE(controller.state().fallen);
  EXPECT_EQ(out.wheel_torque_nm[0], 0.0);
}

TEST(BalanceController, ClampsCommandsAndHoldsOnBadReadings) {
  BalanceController controller{BalanceConfig{}};
  BalancerCommand command;
  command.linear_mps = 5.0;  // above max_linear_mps = 1
  const ActuatorCommand first = controller.update(reading_at(0, 0.0), command);
  EXPECT_EQ(controller.counters().clamped_commands, 1u);
  SensorReading bad = reading_at(5000, 0.0);
  bad.accel_mps2.x() = std::numeric_limits<double>::quiet_NaN();
  const ActuatorCommand held = controller.update(bad, command);
  EXPECT_EQ(controller.counters().bad_sensor_readings, 1u);
  EXPECT_EQ(held.wheel_torque_nm[0], first.wheel_torque_nm[0]);
  EXPECT_EQ(held.knee_target_rad, first.knee_target_rad);
}

TEST(BalanceController, HeightRampsThroughTheKnees) {
  BalanceController controller{BalanceConfig{}};
  BalancerCommand command;
  command.height_m = 0.0;  // below the range: clamped to the lowest height, knee 2.65
  ActuatorCommand out;
  // 0.339 -> 0.122 m at 0.15 m/s takes about 1.45 s; after 0.1 s the knee has moved only a little:
  // dh = 0.015 m, dknee = dh / (0.5 * 0.5 * sin(1.65/2)) = 0.015 / 0.1835 = 0.082 rad.
  for (int i = 0; i <= 20; ++i) out = controller.update(reading_at(i * 5000, 0.0), command);
  EXPECT_NEAR(out.knee_target_rad, 1.65 + 0.082, 0.01);
  for (int i = 21; i < 1000; ++i) out = controller.update(reading_at(i * 5000, 0.0), command);
  EXPECT_NEAR(out.knee_target_rad, 2.65, 1e-9);
  EXPECT_NEAR(out.hip_target_rad, RobotModel::level_hip_rad(2.65), 1e-9);
}

TEST(BalanceController, ArmActionStartsOnChangeOnly) {
  BalanceController controller{BalanceConfig{}};
  BalancerCommand command;
  command.arm = ArmAction::clap;
  // The same action repeated every tick starts it once.
  for (int i = 0; i < 50; ++i) controller.update(reading_at(i * 5000, 0.0), command);
  EXPECT_EQ(controller.arms().counters().actions_started, 1u);
  EXPECT_EQ(controller.state().arm, ArmPhase::preset);
}

TEST(BalanceController, YawErrorGivesDifferentialTorque) {
  BalanceController controller{law(BalanceLaw::cascade)};
  BalancerCommand command;
  command.yaw_rate_radps = 1.0;
  ActuatorCommand out;
  // Ramped at 3 rad/s^2, after 0.1 s the set-point is 0.3 rad/s; the robot does not turn, so the
  // right wheel pushes forward and the left backward: right - left = 2 * (kp * 0.3 + ki * integral).
  for (int i = 0; i <= 20; ++i) out = controller.update(reading_at(i * 5000, 0.0), command);
  EXPECT_GT(out.wheel_torque_nm[1] - out.wheel_torque_nm[0], 2.0 * 1.5 * 0.3 * 0.9);
}

}  // namespace
}  // namespace fogbot::sim
