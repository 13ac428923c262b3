#include "server/ibvs/target_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace fogbot::server::ibvs {
namespace {

// How far one sighting's angle off the normal moves the kept normal: a few frames settle it, and
// one frame's corner noise (a few degrees at 2 m) moves it a third of that.
constexpr double kNormalBlend = 0.3;

}  // namespace

TargetEstimator::TargetEstimator(const PickupConfig& config, const CameraModel& camera)
    : config_(config), camera_(camera), tracker_(config.target_accel_noise_mps2, 0.5) {}

bool TargetEstimator::add_motion(const RobotMotion& motion) {
  return history_.add(motion) == MotionHistory::AddResult::added;
}

PoseLookup TargetEstimator::add_sighting(const Features& features, RobotPose& capture_pose) {
  const PoseLookup lookup = history_.pose_at(features.capture_us, capture_pose);
  // Measurement variance: lateral sigma_px Z / f, depth sigma_px Z^2 / (f s), rotated into the
  // odometry frame (diagonal kept; the cross terms are dropped).
  const Eigen::Vector3d point = camera_point_from_features(features, camera_, config_.tag_size_m);
  const double z = point.z();
  const double lateral = config_.pixel_noise_px * z / camera_.fx_px;
  const double depth = config_.pixel_noise_px * z * z / (camera_.fx_px * config_.tag_size_m);
  const double c = std::cos(capture_pose.heading_rad);
  const double s = std::sin(capture_pose.heading_rad);
  const Eigen::Vector3d variance{c * c * depth * depth + s * s * lateral * lateral,
                                 s * s * depth * depth + c * c * lateral * lateral,
                                 lateral * lateral};
  if (tracker_.initialised() && features.capture_us - tracker_.last_update_us() > 2 * config_.coast_us) {
    tracker_.reset();  // too old to extrapolate from
  }
  tracker_.update(features.capture_us, world_from_camera(capture_pose, point), variance);
  last_sighting_ = features;
  has_sighting_ = true;
  const Eigen::Vector3d tag = tracker_.position_at(features.capture_us);
  TagPlace place = place_.value_or(TagPlace{});
  place.x_m = tag.x();
  place.y_m = tag.y();
  place.moving = target_moving();
  // An angle of exactly 0 is a side without a magnitude (the tag looked at least as wide as high,
  // foreshortening lost in the corners' noise far away): no measurement of the normal.
  if (features.off_normal_rad && std::isfinite(*features.off_normal_rad) && *features.off_normal_rad != 0.0) {
    const double measured = tag_normal_rad(capture_pose, tag.x(), tag.y(), *features.off_normal_rad);
    place.normal_rad = place.normal_measured
                           ? wrap_angle(place.normal_rad + kNormalBlend * wrap_angle(measured - place.normal_rad))
                           : measured;
    place.normal_measured = true;
  } else if (!place_) {
    place.normal_rad = tag_normal_rad(capture_pose, tag.x(), tag.y(), 0.0);  // the line of sight
  }
  place_ = place;
  return lookup;
}

TargetEstimator::State TargetEstimator::state() const {
  return State{history_.state(), tracker_.state(), has_sighting_, last_sighting_, place_};
}

void TargetEstimator::restore(const State& state) {
  history_.restore(state.history);
  tracker_.restore(state.tracker);
  has_sighting_ = state.has_sighting;
  last_sighting_ = state.has_sighting ? state.last_sighting : Features{};
  place_ = state.has_sighting ? state.place : std::nullopt;
}

void shift_times(TargetEstimator::State& state, int64_t delta_us) {
  shift_times(state.history, delta_us);
  shift_times(state.tracker, delta_us);
  if (state.has_sighting) state.last_sighting.capture_us += delta_us;
}

void TargetEstimator::reset_tracker() { tracker_.reset(); }

void TargetEstimator::forget_target() {
  tracker_.reset();
  has_sighting_ = false;
  place_.reset();
}

double TargetEstimator::delay_s(int64_t now_us, int64_t reference_us, int64_t round_trip_us) const {
  return static_cast<double>(std::max<int64_t>(0, now_us - reference_us) + round_trip_us / 2 +
                             config_.robot_response_us) *
         1e-6;
}

bool TargetEstimator::target_moving() const {
  return tracker_.updates() >= 3 && tracker_.velocity_mps().norm() > config_.max_target_speed_mps;
}

bool TargetEstimator::target_slow() const {
  return tracker_.updates() >= 3 && tracker_.horizontal_speed_mps() <= config_.max_target_speed_mps;
}

double TargetEstimator::target_speed_mps() const {
  return tracker_.initialised() ? tracker_.horizontal_speed_mps() : 0.0;
}

TargetEstimate TargetEstimator::estimate(int64_t now_us) const {
  TargetEstimate out;
  if (!has_sighting_) return out;
  // Without fresh odometry the robot's own motion cannot be told from the target's: the tracker would
  // take the first for the second and feed it forward, so fall back to the raw detection.
  const bool odometry_fresh =
      !history_.empty() && now_us - history_.newest().time_us <= config_.frame_timeout_us;
  if (!config_.predict || !tracker_.initialised() || !odometry_fresh) {
    out.valid = true;
    out.features = last_sighting_;
    out.reference_us = last_sighting_.capture_us;
    return out;
  }
  // Bring the target to the newest odometry instant: the robot's own motion since capture is removed
  // by the odometry, the target's by the constant-velocity prediction.
  int64_t reference_us = last_sighting_.capture_us;
  if (!history_.empty()) reference_us = std::max(reference_us, history_.newest().time_us);
  RobotPose pose;
  history_.pose_at(reference_us, pose);
  // A target slower than the commit threshold is taken as static: extrapolating a velocity that is
  // mostly noise over the delay would add more error than it removes (docs/ibvs.md, "Delay").
  const bool moving = target_moving();
  const int64_t predict_to_us = moving ? reference_us : tracker_.last_update_us();
  const Eigen::Vector3d seen = camera_from_world(pose, tracker_.position_at(predict_to_us));
  if (!(seen.z() > 0.05)) return out;
  out.valid = true;
  out.features = features_from_camera_point(seen, camera_, config_.tag_size_m, last_sighting_);
  out.reference_us = reference_us;
  if (config_.feed_forward && moving) {
    Eigen::Vector3d velocity = tracker_.velocity_mps();
    const double speed = velocity.norm();
    if (speed > config_.max_target_speed_estimate_mps) {
      velocity *= config_.max_target_speed_estimate_mps / speed;
    }
    out.target_velocity_camera = camera_vector_from_world(pose, velocity);
  }
  return out;
}

double TargetEstimator::predicted_side(int64_t now_us) const {
  if (!config_.predict || !tracker_.initialised() || history_.empty() || !target_moving()) return 0;
  // Constant velocity for at most the coast plus the frame time-out: a person does not walk straight on.
  const int64_t horizon_us = config_.coast_us + config_.frame_timeout_us;
  const int64_t to_us = std::min(now_us, tracker_.last_update_us() + horizon_us);
  const Eigen::Vector3d seen = camera_from_world(history_.newest_pose(), tracker_.position_at(to_us));
  if (seen.z() > 0.05) {
    const double u_px = camera_.cx_px + camera_.fx_px * seen.x() / seen.z();
    if (std::abs(u_px - config_.target_x_px) <= config_.tolerance_x_px) return 0;  // straight ahead
    return u_px > config_.target_x_px ? -1.0 : 1.0;  // image right: turn right (negative yaw rate)
  }
  return seen.x() > 0 ? -1.0 : 1.0;  // behind the camera plane: camera x points right
}

}  // namespace fogbot::server::ibvs
