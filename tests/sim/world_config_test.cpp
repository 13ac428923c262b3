#include <limits>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sim/scene_runner.hpp"
#include "sim/world.hpp"

namespace fogbot::sim {
namespace {

SceneConfig quick() {
  SceneConfig config;
  config.camera = false;
  return config;
}

TEST(SceneConfig, RejectsBadValues) {
  SceneConfig config = quick();
  EXPECT_NO_THROW(config.validate());
  config.start_height_m = 0.6;  // above the 0.474 m the knee range reaches
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = quick();
  config.floor_friction = 0.0;
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = quick();
  config.slope_rad = 0.5;
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = quick();
  config.tag_id = 587;  // tag36h11 has ids 0..586
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = quick();
  config.box_mass_kg = std::numeric_limits<double>::infinity();
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = quick();
  config.pushes.enabled = true;
  config.pushes.min_interval_s = 5.0;
  config.pushes.max_interval_s = 1.0;
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = quick();
  config.box = BoxPlacement::carrier;
  config.carrier.speed_mps = 10.0;
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = quick();
  config.controller.lean_kp = 0.0;
  EXPECT_THROW(World{config}, std::invalid_argument);
}

TEST(SceneRunner, ParsesSceneNamesAndRejectsBadOptions) {
  SceneKind kind = SceneKind::balance;
  EXPECT_TRUE(parse_scene_kind("carrier", kind));
  EXPECT_EQ(kind, SceneKind::carrier);
  EXPECT_FALSE(parse_scene_kind("dance", kind));
  SceneRunOptions options;
  options.duration_s = -1.0;
  EXPECT_THROW(make_scene_config(options), std::invalid_argument);
  options = SceneRunOptions{};
  options.push_ns = 1000.0;
  EXPECT_THROW(make_scene_config(options), std::invalid_argument);
}

TEST(World, SameSeedSameTrajectory) {
  // Determinism: two worlds with the same seed (noise on) end in bit-identical states after 3 s.
  SceneConfig config = quick();
  config.seed = 7;
  config.pushes.enabled = true;
  config.pushes.min_interval_s = 0.5;
  config.pushes.max_interval_s = 1.0;
  World a(config), b(config);
  BalancerCommand command;
  command.linear_mps = 0.3;
  a.set_command(command);
  b.set_command(command);
  a.step(3'000'000);
  b.step(3'000'000);
  EXPECT_EQ(a.truth().chassis_position_m, b.truth().chassis_position_m);
  EXPECT_EQ(a.state().odom_x_m, b.state().odom_x_m);
  EXPECT_GT(a.truth().pushes, 1u);
  config.seed = 8;
  World c(config);
  c.set_command(command);
  c.step(3'000'000);
  EXPECT_NE(a.truth().chassis_position_m, c.truth().chassis_position_m);
}

TEST(World, StepCarriesRemaindersAndIgnoresNegative) {
  World world(quick());
  // 2.5 ms + 2.5 ms = 5 physics steps of 1 ms; one control tick at t = 0 and one at 5 ms.
  world.step(2500);
  world.step(2500);
  world.step(-100);
  EXPECT_EQ(world.time_us(), 5000);
  EXPECT_EQ(world.counters().physics_steps, 5u);
  EXPECT_EQ(world.counters().control_ticks, 1u);
  world.step(1000);
  EXPECT_EQ(world.counters().control_ticks, 2u);
}

TEST(World, ControllerSeesSensorsNotTruth) {
  // A 0.5 m/s^2 accelerometer bias on x tilts the gravity estimate by atan(0.5 / 9.81) = 0.051 rad:
  // the controller's pitch differs from the true pitch by that much (nose up), the velocity
  // integral absorbs the biased lean, and the robot stays up.
  SceneConfig config = quick();
  config.box = BoxPlacement::none;
  config.imu.accel_bias_mps2 = {0.5, 0.0, 0.0};
  World biased(config);
  biased.step(8'000'000);
  EXPECT_FALSE(biased.truth().fallen);
  EXPECT_NEAR(biased.state().pitch_rad - biased.truth().pitch_rad, -0.051, 0.01);
  // The same bias injected at run time on an unbiased robot.
  config.imu.accel_bias_mps2 = Eigen::Vector3d::Zero();
  World later(config);
  later.step(2'000'000);
  EXPECT_NEAR(later.state().pitch_rad - later.truth().pitch_rad, 0.0, 0.01);
  later.set_imu_bias({0.5, 0.0, 0.0}, Eigen::Vector3d::Zero());
  later.step(6'000'000);
  EXPECT_NEAR(later.state().pitch_rad - later.truth().pitch_rad, -0.051, 0.01);
  EXPECT_FALSE(later.truth().fallen);
}

TEST(SceneRunner, PickupSceneDrivesToTheSpotAndLifts) {
  // Drive 0.70 m by odometry to the grasp spot (about 3 s), settle 1 s, grasp (4.3 s), hold: by
  // 14 s the box has been clear of the table for more than 2 s.
  SceneRunOptions options;
  options.kind = SceneKind::pickup;
  options.duration_s = 14.0;
  std::ostringstream log;
  const SceneReport report = run_scene(options, log);
  EXPECT_TRUE(report.grasp_attempted);
  EXPECT_TRUE(report.pickup_succeeded) << log.str();
  EXPECT_FALSE(report.fallen);
  EXPECT_NE(log.str().find("grasp at"), std::string::npos);
  EXPECT_NE(report.to_json().find("\"pickup_succeeded\": true"), std::string::npos);
}

TEST(SceneRunner, CarrierDodgeMakesThePickupFail) {
  // The person arrives at the spot, the robot grasps at 15 s, the person steps away: no pickup.
  SceneRunOptions options;
  options.kind = SceneKind::carrier;
  options.duration_s = 22.0;
  options.dodge = true;
  std::ostringstream log;
  const SceneReport report = run_scene(options, log);
  EXPECT_TRUE(report.grasp_attempted);
  EXPECT_FALSE(report.pickup_succeeded);
  EXPECT_EQ(report.grasps_failed, 1u);
  EXPECT_FALSE(report.fallen);
}

TEST(World, ExternalControllerThroughSensorsAndActuators) {
  // internal_controller = false (the fogbot-sim --serve path): a BalanceController outside the world
  // reads sensors() and writes set_actuators() every 5 ms and keeps the robot up for 5 s; with zero
  // wheel torque (nobody balancing) the robot falls within those 5 s.
  SceneConfig config = quick();
  config.box = BoxPlacement::none;
  config.internal_controller = false;
  World balanced(config);
  BalanceController controller(config.controller);
  BalancerCommand command;
  command.height_m = config.start_height_m;
  for (int i = 0; i < 1000; ++i) {
    const SensorReading reading = balanced.sensors();
    EXPECT_EQ(reading.time_us, balanced.time_us());
    balanced.set_actuators(controller.update(reading, command));
    balanced.step(5000);
  }
  EXPECT_FALSE(balanced.truth().fallen);
  EXPECT_NEAR(balanced.sensors().joints.knee_rad, 1.65, 0.01);
  World unbalanced(config);
  ActuatorCommand limp;
  limp.knee_target_rad = 1.65;
  limp.hip_target_rad = RobotModel::level_hip_rad(1.65);
  limp.arm_targets = {config.controller.arms.idle, config.controller.arms.idle};
  unbalanced.set_actuators(limp);
  // The start pose is balanced to the model's CoM; a small push starts the fall.
  unbalanced.push({1.0, 0.0, 0.0});
  unbalanced.step(5'000'000);
  EXPECT_TRUE(unbalanced.truth().fallen);
}

}  // namespace
}  // namespace fogbot::sim
