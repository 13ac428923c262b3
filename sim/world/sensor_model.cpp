#include "sim/world/sensor_model.hpp"

#include "sim/world/ode_math.hpp"

namespace fogbot::sim::world_internal {

SensorModel::SensorModel(const OdeScene& o) {
  for (size_t i = 0; i < 2; ++i) wheel_raw_rad_[i] = relative_angle_y(o.shin, o.wheel[i]);
}

void SensorModel::after_step(const OdeScene& o) {
  for (size_t i = 0; i < 2; ++i) {
    const double raw = relative_angle_y(o.shin, o.wheel[i]);
    wheel_angle_rad_[i] += wrap_pi(raw - wheel_raw_rad_[i]);
    wheel_raw_rad_[i] = raw;
  }
}

SensorReading SensorModel::read(const OdeScene& o, int64_t now_us) const {
  SensorReading r;
  r.time_us = now_us;
  r.joints.hip_rad = o.hip_angle();
  r.joints.knee_rad = o.knee_angle();
  r.joints.arms = {o.arm_angles(0), o.arm_angles(1)};
  const Eigen::Vector3d axis = body_rotation(o.shin).col(1);
  for (size_t i = 0; i < 2; ++i) {
    r.wheel_angle_rad[i] = wheel_angle_rad_[i];
    r.wheel_rate_radps[i] = axis.dot(body_angular_velocity(o.wheel[i]) - body_angular_velocity(o.shin));
  }
  r.accel_mps2 = accel_mps2_;
  r.gyro_radps = gyro_radps_;
  return r;
}

SensorReading SensorModel::sample(const OdeScene& o, int64_t now_us, double dt_s, const ImuConfig& imu,
                                  std::mt19937_64& rng) {
  SensorReading reading = read(o, now_us);
  const Eigen::Matrix3d rc = body_rotation(o.chassis);
  const Eigen::Vector3d velocity = body_velocity(o.chassis);
  const Eigen::Vector3d acceleration =
      have_velocity_ ? Eigen::Vector3d((velocity - last_velocity_mps_) / dt_s) : Eigen::Vector3d::Zero();
  last_velocity_mps_ = velocity;
  have_velocity_ = true;
  const auto noise = [this, &rng](double sigma) {
    return Eigen::Vector3d(sigma * normal_(rng), sigma * normal_(rng), sigma * normal_(rng));
  };
  reading.accel_mps2 = rc.transpose() * (acceleration - o.gravity_mps2) + imu.accel_bias_mps2 +
                       noise(imu.accel_noise_mps2);
  reading.gyro_radps = rc.transpose() * body_angular_velocity(o.chassis) + imu.gyro_bias_radps +
                       noise(imu.gyro_noise_radps);
  accel_mps2_ = reading.accel_mps2;
  gyro_radps_ = reading.gyro_radps;
  return reading;
}

}  // namespace fogbot::sim::world_internal
