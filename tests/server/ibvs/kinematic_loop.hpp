#pragma once
// A small pure kinematic closed loop for the IBVS pickup controller, used by the closed-loop test and by
// bench/ibvs_closed_loop.cpp: a unicycle robot with a height DOF and a first-order velocity lag (the
// balancer), a pinhole camera on the yaw axis, a tag that is static or carried at constant velocity,
// sampled and delayed detections, delayed telemetry and delayed commands. Header-only test support.
//
// Delays: "delay" is the capture-to-controller latency of the detections; telemetry and commands each
// take half of it one way, and the controller is told a round trip equal to it.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <functional>
#include <numbers>
#include <random>

#include "server/ibvs/pickup_controller.hpp"

namespace fogbot::server::ibvs::testing {

struct LoopScenario {
  uint64_t seed = 1;
  double delay_s = 0.3;
  double target_speed_mps = 0;    // 0: static target
  double move_duration_s = 6;     // the carrier walks this long, then stands still
  double camera_rate_hz = 5;      // detections per second
  double frame_drop = 0.05;       // probability that a frame's detection misses the tag
  double pixel_noise_px = 0.5;
  double robot_lag_s = 0.15;      // first-order velocity lag of the balancer (randomised +-50 %)
  double move_box_during_grasp_m = 0;  // >0: the box is moved this far sideways 0.4 s into a grasp
  double time_limit_s = 90;
};

struct LoopResult {
  bool done = false;               // the controller ended in Phase::done
  int grasp_attempts = 0;
  bool first_attempt_in_tolerance = false;
  double time_to_done_s = -1;      // start to the controller's done
  double time_to_first_commit_s = -1;
  double max_overshoot_m = 0;      // how much closer than the grasp distance the robot came (static)
  int size_swings = 0;             // sign changes of the true size error beyond +-2 tolerances
  double commit_error_x_px = 0;    // true errors when the first grasp request reached the robot
  double commit_error_y_px = 0;
  double commit_error_size_px = 0;
  int retries = 0;
  bool saw_lost = false;
  Phase final_phase = Phase::idle;
};

class KinematicLoop {
 public:
  KinematicLoop(const LoopScenario& scenario, const PickupConfig& config, const CameraModel& camera)
      : s_(scenario), config_(config), camera_(camera), rng_(scenario.seed) {
    std::uniform_real_distribution<double> u(0.0, 1.0);
    robot_lag_s_ = s_.robot_lag_s * (0.5 + u(rng_));
    const double range = 1.5 + 2.0 * u(rng_);
    const double bearing = (u(rng_) * 2 - 1) * 15.0 * std::numbers::pi / 180.0;
    tag_ = {range * std::cos(bearing), range * std::sin(bearing), height_m_ + (u(rng_) * 2 - 1) * 0.12};
    if (s_.target_speed_mps > 0) {
      const double direction = bearing + (u(rng_) * 2 - 1) * 100.0 * std::numbers::pi / 180.0;
      tag_velocity_ = {s_.target_speed_mps * std::cos(direction),
                       s_.target_speed_mps * std::sin(direction), 0.0};
    }
    frame_phase_s_ = u(rng_) / s_.camera_rate_hz;
    telemetry_phase_s_ = u(rng_) * 0.05;
  }

  /// Runs the trial. after_step, if given, is called after every controller step with the controller
  /// and the step's time (a test may replace the controller by a copy that must continue alike).
  LoopResult run(const std::function<void(PickupController&, int64_t)>& after_step = {}) {
    PickupController controller(config_, camera_);
    controller.set_round_trip_us(static_cast<int64_t>(s_.delay_s * 1e6));
    const double dt = 0.005;
    const double period = 1.0 / config_.rate_hz;
    double next_step = 0.02;
    double next_frame = frame_phase_s_;
    double next_telemetry = telemetry_phase_s_;
    controller.start(0);
    LoopResult result;
    double prev_size_sign = 0;
    const double z_star = camera_.fx_px * config_.tag_size_m / config_.target_size_px;
    bool was_within_2tol_far = false;
    for (double t = 0; t < s_.time_limit_s; t += dt) {
      // World: the carrier walks, then stops (and never walks into the robot).
      const Eigen::Vector3d rel = tag_ - Eigen::Vector3d{x_, y_, height_m_};
      if (t < s_.move_duration_s && std::hypot(rel.x(), rel.y()) > 0.8) tag_ += tag_velocity_ * dt;
      if (grasping_ && !box_moved_ && s_.move_box_during_grasp_m > 0 && t > grasp_start_s_ + 0.4) {
        tag_ += Eigen::Vector3d{-std::sin(heading_), std::cos(heading_), 0.0} * s_.move_box_during_grasp_m;
        box_moved_ = true;
      }
      // Robot: the command held by the edge (zeroed 0.5 s after the last arrival), first-order lag.
      while (!commands_.empty() && commands_.front().first <= t) {
        command_ = commands_.front().second;
        last_command_s_ = commands_.front().first;
        commands_.pop_front();
        if (command_.abort_grasp) grasping_ = false;
        // Level-triggered grasp request, re-armed by the first command without it (so requests still
        // in flight after a report do not start a second grasp).
        if (!command_.grasp) grasp_armed_ = true;
        if (command_.grasp && !grasping_ && grasp_armed_) {
          grasp_armed_ = false;
          grasping_ = true;
          grasp_start_s_ = t;
          ++result.grasp_attempts;
        }
      }
      PickupCommand held = command_;
      if (t - last_command_s_ > 0.5) held = PickupCommand{};
      if (grasping_) held = PickupCommand{};
      const double a = std::min(1.0, dt / robot_lag_s_);
      v_ += a * (held.linear_mps - v_);
      w_ += a * (held.yaw_rate_radps - w_);
      hd_ += a * (held.height_rate_mps - hd_);
      x_ += v_ * std::cos(heading_) * dt;
      y_ += v_ * std::sin(heading_) * dt;
      heading_ += w_ * dt;
      height_m_ = std::clamp(height_m_ + hd_ * dt, 0.30, 0.70);

      const Truth truth = observe();
      if (truth.in_front && s_.target_speed_mps == 0) {
        result.max_overshoot_m = std::max(result.max_overshoot_m, z_star - truth.depth_m);
      }
      if (truth.in_front) {
        const double es = truth.size_px - config_.target_size_px;
        if (std::abs(es) > 2 * config_.tolerance_size_px) {
          const double sign = es > 0 ? 1.0 : -1.0;
          if (prev_size_sign != 0 && sign != prev_size_sign && was_within_2tol_far) ++result.size_swings;
          prev_size_sign = sign;
          was_within_2tol_far = true;
        }
      }
      // The robot reports the grasp 1.5 s after it began; it succeeds if the tag is within tolerance.
      if (grasping_ && t >= grasp_start_s_ + 0.3 && !commit_recorded_) {
        commit_recorded_ = true;
        result.commit_error_x_px = truth.x_px - config_.target_x_px;
        result.commit_error_y_px = truth.y_px - config_.target_y_px;
        result.commit_error_size_px = truth.size_px - config_.target_size_px;
        result.first_attempt_in_tolerance = within(truth);
      }
      if (grasping_ && t >= grasp_start_s_ + 1.5) {
        grasping_ = false;
        reports_.push_back({t + s_.delay_s / 2, within(truth)});
      }
      while (!reports_.empty() && reports_.front().first <= t) {
        controller.on_grasp_result(reports_.front().second, to_us(t));
        reports_.pop_front();
      }
      // Sensors.
      if (t >= next_frame) {
        next_frame += 1.0 / s_.camera_rate_hz;
        Features f;
        f.capture_us = to_us(t);
        f.tag_id = 7;
        std::uniform_real_distribution<double> u(0.0, 1.0);
        std::normal_distribution<double> n(0.0, s_.pixel_noise_px);
        f.visible = truth.visible && u(rng_) >= s_.frame_drop;
        if (f.visible) {
          f.centre_x_px = truth.x_px + n(rng_);
          f.centre_y_px = truth.y_px + n(rng_);
          f.size_px = truth.size_px + n(rng_);
        }
        std::uniform_real_distribution<double> jitter(0.0, 0.02);
        frames_.push_back({t + s_.delay_s + jitter(rng_), f});
      }
      while (!frames_.empty() && frames_.front().first <= t) {
        controller.on_features(frames_.front().second);
        frames_.pop_front();
      }
      if (t >= next_telemetry) {
        next_telemetry += 0.05;
        telemetry_.push_back({t + s_.delay_s / 2, RobotMotion{to_us(t), x_, y_, heading_, height_m_}});
      }
      while (!telemetry_.empty() && telemetry_.front().first <= t) {
        controller.on_robot_motion(telemetry_.front().second);
        telemetry_.pop_front();
      }
      // Controller.
      if (t >= next_step) {
        next_step += period;
        const PickupCommand c = controller.step(to_us(t));
        commands_.push_back({t + s_.delay_s / 2, c});
        if (after_step) after_step(controller, to_us(t));
        const PickupStatus st = controller.status();
        if (st.phase == Phase::lost) result.saw_lost = true;
        if (st.phase == Phase::grasp && result.time_to_first_commit_s < 0) result.time_to_first_commit_s = t;
        if (st.phase == Phase::done || st.phase == Phase::failed) {
          result.done = st.phase == Phase::done;
          result.time_to_done_s = t;
          break;
        }
      }
    }
    result.final_phase = controller.status().phase;
    result.retries = controller.status().retries;
    return result;
  }

 private:
  struct Truth {
    bool in_front = false;
    bool visible = false;
    double x_px = 0, y_px = 0, size_px = 0, depth_m = 0;
  };

  static int64_t to_us(double t_s) { return static_cast<int64_t>(std::llround(t_s * 1e6)); }

  Truth observe() const {
    Truth truth;
    const Eigen::Vector3d point =
        camera_from_world(RobotPose{x_, y_, heading_, height_m_}, tag_);
    if (point.z() <= 0.1) return truth;
    truth.in_front = true;
    truth.depth_m = point.z();
    truth.x_px = camera_.cx_px + camera_.fx_px * point.x() / point.z();
    truth.y_px = camera_.cy_px + camera_.fy_px * point.y() / point.z();
    truth.size_px = camera_.fx_px * config_.tag_size_m / point.z();
    const double half = truth.size_px / 2;
    truth.visible = point.z() < 6.0 && truth.x_px - half >= 0 && truth.x_px + half <= camera_.width_px - 1 &&
                    truth.y_px - half >= 0 && truth.y_px + half <= camera_.height_px - 1;
    return truth;
  }

  bool within(const Truth& truth) const {
    return truth.in_front && std::abs(truth.x_px - config_.target_x_px) <= config_.tolerance_x_px &&
           std::abs(truth.y_px - config_.target_y_px) <= config_.tolerance_y_px &&
           std::abs(truth.size_px - config_.target_size_px) <= config_.tolerance_size_px;
  }

  LoopScenario s_;
  PickupConfig config_;
  CameraModel camera_;
  std::mt19937_64 rng_;
  double robot_lag_s_ = 0.15;
  double x_ = 0, y_ = 0, heading_ = 0, height_m_ = 0.5;
  double v_ = 0, w_ = 0, hd_ = 0;
  Eigen::Vector3d tag_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tag_velocity_ = Eigen::Vector3d::Zero();
  double frame_phase_s_ = 0, telemetry_phase_s_ = 0;
  PickupCommand command_{};
  double last_command_s_ = -1;
  bool grasping_ = false;
  bool grasp_armed_ = true;
  bool box_moved_ = false;
  bool commit_recorded_ = false;
  double grasp_start_s_ = 0;
  std::deque<std::pair<double, PickupCommand>> commands_;
  std::deque<std::pair<double, Features>> frames_;
  std::deque<std::pair<double, RobotMotion>> telemetry_;
  std::deque<std::pair<double, bool>> reports_;
};

inline LoopResult run_loop(const LoopScenario& scenario, const PickupConfig& config,
                           const CameraModel& camera = CameraModel{}) {
  return KinematicLoop(scenario, config, camera).run();
}

}  // namespace fogbot::server::ibvs::testing
