// Internal to World: what the robot's sensors read from the ODE bodies. Joint encoders are exact;
// the wheel encoders are unwrapped every physics step (1 kHz, at most ~0.02 rad per step at full
// speed); the IMU at the chassis centre is sampled at each control tick: accelerometer
// R^T (a - g) + bias + noise, with a from the chassis velocity's difference over the tick, and gyro
// R^T w + bias + noise (docs/sim.md).
#pragma once

#include <array>
#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "sim/balance_law.hpp"
#include "sim/scene_config.hpp"
#include "sim/world/ode_scene.hpp"

namespace fogbot::sim::world_internal {

class SensorModel {
 public:
  /// Starts the unwrapped wheel encoders at zero in the scene's start pose.
  explicit SensorModel(const OdeScene& scene);

  /// Unwraps the wheel encoders after a physics step.
  void after_step(const OdeScene& scene);

  /// The joint and wheel encoders now (at now_us), with the IMU's last sample.
  SensorReading read(const OdeScene& scene, int64_t now_us) const;

  /// A control tick's reading: read() with a new IMU sample over the tick's dt_s. The noise is drawn
  /// from rng (the world's generator: IMU noise and pushes share one sequence per seed).
  SensorReading sample(const OdeScene& scene, int64_t now_us, double dt_s, const ImuConfig& imu,
                       std::mt19937_64& rng);

 private:
  std::array<double, 2> wheel_angle_rad_{};  // unwrapped
  std::array<double, 2> wheel_raw_rad_{};    // as ODE gives them, in (-pi, pi]
  Eigen::Vector3d last_velocity_mps_ = Eigen::Vector3d::Zero();
  bool have_velocity_ = false;
  Eigen::Vector3d accel_mps2_{0.0, 0.0, 9.81};  // the last IMU sample (SensorReading's defaults)
  Eigen::Vector3d gyro_radps_ = Eigen::Vector3d::Zero();
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace fogbot::sim::world_internal
