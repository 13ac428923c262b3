#include "server/ibvs/kalman.hpp"

#include <cmath>
#include <stdexcept>

namespace fogbot::server::ibvs {

ConstantVelocityKalman::ConstantVelocityKalman(double accel_noise_mps2,
                                               double initial_velocity_sigma_mps)
    : accel_variance_(accel_noise_mps2 * accel_noise_mps2),
      initial_velocity_variance_(initial_velocity_sigma_mps * initial_velocity_sigma_mps) {
  if (!(accel_noise_mps2 > 0) || !std::isfinite(accel_noise_mps2)) {
    throw std::invalid_argument("ConstantVelocityKalman: accel_noise_mps2 must be finite and > 0");
  }
  if (!(initial_velocity_sigma_mps > 0) || !std::isfinite(initial_velocity_sigma_mps)) {
    throw std::invalid_argument(
        "ConstantVelocityKalman: initial_velocity_sigma_mps must be finite and > 0");
  }
}

void ConstantVelocityKalman::reset() {
  initialised_ = false;
  updates_ = 0;
  last_us_ = 0;
  state_.setZero();
  covariance_.setZero();
}

ConstantVelocityKalman::State ConstantVelocityKalman::state() const {
  return State{initialised_, updates_, last_us_, state_, covariance_};
}

void ConstantVelocityKalman::restore(const State& state) {
  reset();
  if (!state.initialised) return;
  initialised_ = true;
  updates_ = state.updates;
  last_us_ = state.last_us;
  state_ = state.state;
  covariance_ = state.covariance;
}

void ConstantVelocityKalman::predict_to(int64_t t_us) {
  const double dt = static_cast<double>(t_us - last_us_) * 1e-6;
  if (dt <= 0) return;
  Eigen::Matrix2d F;
  F << 1.0, dt, 0.0, 1.0;
  // Discretised continuous white acceleration: Q = q [dt^3/3, dt^2/2; dt^2/2, dt].
  Eigen::Matrix2d Q;
  Q << dt * dt * dt / 3.0, dt * dt / 2.0, dt * dt / 2.0, dt;
  state_ = F * state_;
  covariance_ = F * covariance_ * F.transpose() + accel_variance_ * Q;
  last_us_ = t_us;
}

bool ConstantVelocityKalman::update(int64_t t_us, double position_m, double variance_m2) {
  if (!std::isfinite(position_m) || !(variance_m2 > 0) || !std::isfinite(variance_m2)) return false;
  if (!initialised_) {
    initialised_ = true;
    updates_ = 1;
    last_us_ = t_us;
    state_ << position_m, 0.0;
    covariance_ << variance_m2, 0.0, 0.0, initial_velocity_variance_;
    return true;
  }
  if (t_us < last_us_) return false;
  predict_to(t_us);
  // Scalar measurement of position: H = [1 0].
  const double innovation = position_m - state_(0);
  const double s = covariance_(0, 0) + variance_m2;
  const Eigen::Vector2d gain = covariance_.col(0) / s;
  state_ += gain * innovation;
  const Eigen::Matrix2d identity = Eigen::Matrix2d::Identity();
  Eigen::Matrix<double, 1, 2> H;
  H << 1.0, 0.0;
  // Joseph form keeps the covariance symmetric positive definite.
  const Eigen::Matrix2d IKH = identity - gain * H;
  covariance_ = IKH * covariance_ * IKH.transpose() + variance_m2 * gain * gain.transpose();
  ++updates_;
  return true;
}

double ConstantVelocityKalman::position_at(int64_t t_us) const {
  return state_(0) + state_(1) * static_cast<double>(t_us - last_us_) * 1e-6;
}

TargetTracker::TargetTracker(double accel_noise_mps2, double initial_velocity_sigma_mps)
    : axes_{ConstantVelocityKalman(accel_noise_mps2, initial_velocity_sigma_mps),
            ConstantVelocityKalman(accel_noise_mps2, initial_velocity_sigma_mps),
            ConstantVelocityKalman(accel_noise_mps2, initial_velocity_sigma_mps)} {}

TargetTracker::State TargetTracker::state() const {
  return State{{axes_[0].state(), axes_[1].state(), axes_[2].state()}};
}

void TargetTracker::restore(const State& state) {
  for (int i = 0; i < 3; ++i) axes_[i].restore(state.axes[static_cast<size_t>(i)]);
}

void shift_times(TargetTracker::State& state, int64_t delta_us) {
  for (auto& axis : state.axes) {
    if (axis.initialised) axis.last_us += delta_us;
  }
}

void TargetTracker::reset() {
  for (auto& axis : axes_) axis.reset();
}

bool TargetTracker::update(int64_t t_us, const Eigen::Vector3d& position_m,
                           const Eigen::Vector3d& variance_m2) {
  if (!position_m.allFinite() || !variance_m2.allFinite() || !(variance_m2.minCoeff() > 0)) {
    return false;
  }
  if (initialised() && t_us < last_update_us()) return false;
  for (int i = 0; i < 3; ++i) axes_[i].update(t_us, position_m(i), variance_m2(i));
  return true;
}

Eigen::Vector3d TargetTracker::position_at(int64_t t_us) const {
  return {axes_[0].position_at(t_us), axes_[1].position_at(t_us), axes_[2].position_at(t_us)};
}

Eigen::Vector3d TargetTracker::velocity_mps() const {
  return {axes_[0].velocity_mps(), axes_[1].velocity_mps(), axes_[2].velocity_mps()};
}

double TargetTracker::horizontal_speed_mps() const {
  return std::hypot(axes_[0].velocity_mps(), axes_[1].velocity_mps());
}

}  // namespace fogbot::server::ibvs
