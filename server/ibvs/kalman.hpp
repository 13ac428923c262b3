#pragma once
// Constant-velocity Kalman filters for predicting a moving target. The target is tracked in the
// robot's odometry frame, i.e. after removing the robot's own motion from the image measurements, so a
// target carried at constant velocity is a constant-velocity state there (docs/ibvs.md).
#include <array>
#include <cstdint>

#include <Eigen/Core>

namespace fogbot::server::ibvs {

/// One axis: state (position, velocity), white-acceleration process noise.
class ConstantVelocityKalman {
 public:
  /// accel_noise_mps2: standard deviation of the unmodelled acceleration (q = sigma^2, in m^2/s^3).
  /// initial_velocity_sigma_mps: prior uncertainty of the velocity at the first measurement.
  /// Throws std::invalid_argument if either is not finite and > 0.
  ConstantVelocityKalman(double accel_noise_mps2, double initial_velocity_sigma_mps);

  /// What the filter carries from one update to the next (the noise figures are configuration). When
  /// not initialised the rest is unused.
  struct State {
    bool initialised = false;
    int updates = 0;
    int64_t last_us = 0;
    Eigen::Vector2d state = Eigen::Vector2d::Zero();  // position (m), velocity (m/s)
    Eigen::Matrix2d covariance = Eigen::Matrix2d::Zero();
  };
  State state() const;
  /// Continues from a snapshot; an uninitialised one is a reset().
  void restore(const State& state);

  void reset();
  bool initialised() const { return initialised_; }
  int updates() const { return updates_; }
  int64_t last_update_us() const { return last_us_; }

  /// Predicts to t_us and fuses a position measurement of variance variance_m2 (> 0).
  /// Returns false (ignores it) if t_us is older than the last update or the input is not finite.
  bool update(int64_t t_us, double position_m, double variance_m2);

  /// Position extrapolated to t_us at constant velocity (t_us may be before or after the last update).
  double position_at(int64_t t_us) const;
  double velocity_mps() const { return state_(1); }
  double position_variance() const { return covariance_(0, 0); }
  double velocity_variance() const { return covariance_(1, 1); }

 private:
  void predict_to(int64_t t_us);

  double accel_variance_;
  double initial_velocity_variance_;
  bool initialised_ = false;
  int updates_ = 0;
  int64_t last_us_ = 0;
  Eigen::Vector2d state_ = Eigen::Vector2d::Zero();
  Eigen::Matrix2d covariance_ = Eigen::Matrix2d::Zero();
};

/// Three independent axes of a point in the odometry frame.
class TargetTracker {
 public:
  TargetTracker(double accel_noise_mps2, double initial_velocity_sigma_mps);

  /// The three axes' filters (x, y, z of the odometry frame).
  struct State {
    std::array<ConstantVelocityKalman::State, 3> axes{};
  };
  State state() const;
  void restore(const State& state);

  void reset();
  bool initialised() const { return axes_[0].initialised(); }
  int updates() const { return axes_[0].updates(); }
  int64_t last_update_us() const { return axes_[0].last_update_us(); }

  /// Fuses a measured position with per-axis variances. False if out of order or not finite.
  bool update(int64_t t_us, const Eigen::Vector3d& position_m, const Eigen::Vector3d& variance_m2);
  Eigen::Vector3d position_at(int64_t t_us) const;
  Eigen::Vector3d velocity_mps() const;
  /// Horizontal speed (x, y of the odometry frame).
  double horizontal_speed_mps() const;

 private:
  ConstantVelocityKalman axes_[3];
};

/// Moves the filters' time (last_us of an initialised axis, the only time field) by delta_us.
void shift_times(TargetTracker::State& state, int64_t delta_us);

}  // namespace fogbot::server::ibvs
