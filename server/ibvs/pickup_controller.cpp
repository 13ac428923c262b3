#include "server/ibvs/pickup_controller.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <stdexcept>
#include <string>

#include "server/ibvs/gain_schedule.hpp"
#include "server/ibvs/interaction.hpp"

namespace fogbot::server::ibvs {

const char* to_string(Phase phase) {
  switch (phase) {
    case Phase::idle: return "idle";
    case Phase::approach: return "approach";
    case Phase::align_height: return "align_height";
    case Phase::grasp: return "grasp";
    case Phase::done: return "done";
    case Phase::failed: return "failed";
    case Phase::lost: return "lost";
    case Phase::back_off: return "back_off";
  }
  return "unknown";
}

const char* to_string(Reason reason) {
  switch (reason) {
    case Reason::not_started: return "not started";
    case Reason::cancelled: return "cancelled by the operator";
    case Reason::waiting_for_tag: return "waiting for the tag";
    case Reason::centring: return "phase 1: centre line and size";
    case Reason::aligning_height: return "phase 2: height";
    case Reason::dwelling: return "in tolerance, dwelling";
    case Reason::target_moving: return "in tolerance, target still moving";
    case Reason::coasting: return "tag not seen, coasting on the prediction";
    case Reason::lost_waiting: return "lost, waiting";
    case Reason::searching: return "tag left the view, searching";
    case Reason::no_frames: return "no camera frames, waiting";
    case Reason::grasp_requested: return "phase 3: grasp requested";
    case Reason::grasp_succeeded: return "grasp succeeded";
    case Reason::grasp_failed: return "grasp failed";
    case Reason::grasp_timeout: return "no grasp report in time";
    case Reason::box_moved: return "box moved during the grasp";
    case Reason::backing_off: return "backing off to retry";
    case Reason::retries_exhausted: return "retries exhausted";
    case Reason::pickup_timeout: return "pickup timed out";
    case Reason::bad_estimate: return "tag estimate at or behind the camera";
  }
  return "unknown";
}

namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("PickupConfig: ") + what);
}

bool positive_finite(double value) { return value > 0 && std::isfinite(value); }

double clamp_abs(double value, double limit) { return std::clamp(value, -limit, limit); }

}  // namespace

void validate(const PickupConfig& c, const CameraModel& camera) {
  validate(camera);
  require(positive_finite(c.tag_size_m), "tag_size_m must be finite and > 0");
  require(positive_finite(c.target_size_px), "target_size_px must be finite and > 0");
  require(c.target_size_px < std::min(camera.width_px, camera.height_px),
          "target_size_px must fit in the image");
  require(c.target_x_px >= 0 && c.target_x_px < camera.width_px,
          "target_x_px must lie in the image");
  require(c.target_y_px >= 0 && c.target_y_px < camera.height_px,
          "target_y_px must lie in the image");
  require(positive_finite(c.tolerance_x_px) && positive_finite(c.tolerance_y_px) &&
              positive_finite(c.tolerance_size_px),
          "tolerances must be finite and > 0");
  require(c.tolerance_size_px < c.target_size_px, "tolerance_size_px must be < target_size_px");
  require(positive_finite(c.lambda_per_s), "lambda_per_s must be finite and > 0");
  require(positive_finite(c.rate_hz) && c.rate_hz <= 100, "rate_hz must be in (0, 100]");
  require(c.lambda_per_s / c.rate_hz < 2.0,
          "lambda_per_s / rate_hz must be < 2 (unstable even without delay)");
  require(c.coast_us >= 0, "coast_us must be >= 0");
  require(c.frame_timeout_us > 0, "frame_timeout_us must be > 0");
  require(positive_finite(c.search_yaw_rate_radps), "search_yaw_rate_radps must be finite and > 0");
  require(c.search_timeout_us >= 0, "search_timeout_us must be >= 0");
  require(positive_finite(c.search_sweep_rad) && c.search_sweep_rad <= 3.2, "search_sweep_rad must be in (0, 3.2]");
  require(c.occlusion_wait_us >= 0, "occlusion_wait_us must be >= 0");
  require(c.search_too_close_factor > 0 && std::isfinite(c.search_too_close_factor),
          "search_too_close_factor must be finite and > 0");
  require(c.search_reverse_m >= 0 && std::isfinite(c.search_reverse_m), "search_reverse_m must be >= 0");
  require(positive_finite(c.search_reverse_speed_mps), "search_reverse_speed_mps must be finite and > 0");
  require(positive_finite(c.max_linear_mps) && positive_finite(c.max_yaw_rate_radps) &&
              positive_finite(c.max_height_rate_mps),
          "speed limits must be finite and > 0");
  require(c.dwell_steps >= 1, "dwell_steps must be >= 1");
  require(c.commit_fraction > 0 && c.commit_fraction <= 1, "commit_fraction must be in (0, 1]");
  require(c.max_retries >= 0 && c.max_retries <= 100, "max_retries must be in [0, 100]");
  require(c.target_tag_id >= -1, "target_tag_id must be >= -1");
  require(positive_finite(c.max_target_speed_mps), "max_target_speed_mps must be finite and > 0");
  require(c.edge_margin_px >= 0 && std::isfinite(c.edge_margin_px), "edge_margin_px must be >= 0");
  require(c.fallback_factor >= 1 && std::isfinite(c.fallback_factor), "fallback_factor must be >= 1");
  require(c.box_moved_factor >= 1 && std::isfinite(c.box_moved_factor),
          "box_moved_factor must be >= 1");
  require(c.box_moved_frames >= 1, "box_moved_frames must be >= 1");
  require(positive_finite(c.backoff_distance_m), "backoff_distance_m must be finite and > 0");
  require(positive_finite(c.backoff_speed_mps) && c.backoff_speed_mps <= c.max_linear_mps,
          "backoff_speed_mps must be in (0, max_linear_mps]");
  require(c.grasp_timeout_us > 0, "grasp_timeout_us must be > 0");
  require(c.pickup_timeout_us > 0, "pickup_timeout_us must be > 0");
  require(c.default_round_trip_us >= 0, "default_round_trip_us must be >= 0");
  require(c.robot_response_us >= 0, "robot_response_us must be >= 0");
  require(positive_finite(c.pixel_noise_px), "pixel_noise_px must be finite and > 0");
  require(positive_finite(c.target_accel_noise_mps2), "target_accel_noise_mps2 must be finite and > 0");
  require(positive_finite(c.max_target_speed_estimate_mps),
          "max_target_speed_estimate_mps must be finite and > 0");
}

PickupController::PickupController(const PickupConfig& config, const CameraModel& camera)
    : config_(config), camera_(camera), tracker_(config.target_accel_noise_mps2, 0.5) {
  validate(config_, camera_);
  rtt_us_ = config_.default_round_trip_us;
  status_.target_size_px = config_.target_size_px;
  set_phase(Phase::idle, Reason::not_started);
}

void PickupController::set_reason(Reason reason) {
  status_.reason_code = reason;
  status_.reason = to_string(reason);
}

void PickupController::set_phase(Phase phase, Reason reason) {
  if (phase != Phase::grasp) hands_closed_ = false;
  phase_ = phase;
  status_.phase = phase;
  set_reason(reason);
}

void PickupController::start(int64_t now_us) {
  if (phase_ == Phase::grasp || phase_ == Phase::back_off) abort_once_ = true;
  start_us_ = now_us;
  pending_count_ = 0;
  newest_arrived_capture_us_ = INT64_MIN;
  tracker_.reset();
  locked_tag_id_ = config_.target_tag_id;
  seen_ = false;
  newest_frame_capture_us_ = now_us;
  lost_since_us_ = INT64_MIN;
  occlusion_pending_ = false;
  dwell_count_ = 0;
  retries_ = 0;
  box_moved_count_ = 0;
  status_ = PickupStatus{};
  status_.target_size_px = config_.target_size_px;
  status_.tag_id = locked_tag_id_;
  set_phase(Phase::approach, Reason::waiting_for_tag);
}

void PickupController::cancel(int64_t now_us) {
  if (phase_ == Phase::grasp || phase_ == Phase::back_off) abort_once_ = true;
  pending_count_ = 0;
  status_.elapsed_s = static_cast<double>(now_us - start_us_) * 1e-6;
  set_phase(Phase::idle, Reason::cancelled);
}

void PickupController::on_features(const Features& features) {
  if (phase_ == Phase::idle || phase_ == Phase::done || phase_ == Phase::failed) return;
  if (features.capture_us <= newest_arrived_capture_us_) {
    ++counters_.features_out_of_order;
    return;
  }
  if (features.visible &&
      (!std::isfinite(features.centre_x_px) || !std::isfinite(features.centre_y_px) ||
       !std::isfinite(features.size_px) || !(features.size_px > 0))) {
    ++counters_.features_invalid;
    return;
  }
  newest_arrived_capture_us_ = features.capture_us;
  if (pending_count_ == pending_capacity) {
    // Keep the newest: drop the oldest pending frame.
    std::move(pending_.begin() + 1, pending_.end(), pending_.begin());
    --pending_count_;
    ++counters_.features_dropped_full;
  }
  pending_[pending_count_++] = features;
}

void PickupController::on_robot_motion(const RobotMotion& motion) {
  if (history_.add(motion) != MotionHistory::AddResult::added) ++counters_.motion_rejected;
}

void PickupController::on_grasp_result(bool succeeded, int64_t now_us) {
  if (phase_ != Phase::grasp) {
    ++counters_.grasp_results_unexpected;
    return;
  }
  if (succeeded) {
    status_.elapsed_s = static_cast<double>(now_us - start_us_) * 1e-6;
    set_phase(Phase::done, Reason::grasp_succeeded);
  } else {
    fail_or_retry(now_us, Reason::grasp_failed);
  }
}

void PickupController::set_round_trip_us(int64_t rtt_us) {
  if (rtt_us >= 0) rtt_us_ = rtt_us;
}

void PickupController::process_pending() {
  for (size_t i = 0; i < pending_count_; ++i) process_one(pending_[i]);
  pending_count_ = 0;
}

void PickupController::process_one(const Features& features) {
  newest_frame_capture_us_ = std::max(newest_frame_capture_us_, features.capture_us);
  if (!features.visible) {
    ++counters_.features_not_visible;
    return;
  }
  if (locked_tag_id_ >= 0 && features.tag_id != locked_tag_id_) {
    ++counters_.features_other_tag;
    return;
  }
  if (locked_tag_id_ < 0) locked_tag_id_ = features.tag_id;
  status_.tag_id = locked_tag_id_;
  ++counters_.features_accepted;

  RobotPose pose;
  const PoseLookup lookup = history_.pose_at(features.capture_us, pose);
  if (lookup == PoseLookup::clamped_old || lookup == PoseLookup::clamped_new) {
    ++counters_.pose_not_covered;
  }
  // Measurement variance: lateral sigma_px Z / f, depth sigma_px Z^2 / (f s), rotated into the
  // odometry frame (diagonal kept; the cross terms are dropped).
  const Eigen::Vector3d point = camera_point_from_features(features, camera_, config_.tag_size_m);
  const double z = point.z();
  const double lateral = config_.pixel_noise_px * z / camera_.fx_px;
  const double depth = config_.pixel_noise_px * z * z / (camera_.fx_px * config_.tag_size_m);
  const double c = std::cos(pose.heading_rad);
  const double s = std::sin(pose.heading_rad);
  const Eigen::Vector3d variance{c * c * depth * depth + s * s * lateral * lateral,
                                 s * s * depth * depth + c * c * lateral * lateral,
                                 lateral * lateral};
  if (tracker_.initialised() && features.capture_us - tracker_.last_update_us() > 2 * config_.coast_us) {
    tracker_.reset();  // too old to extrapolate from
  }
  tracker_.update(features.capture_us, world_from_camera(pose, point), variance);
  last_visible_ = features;
  seen_ = true;

  if (phase_ == Phase::grasp && !hands_closed_ && features.capture_us >= grasp_since_us_) {
    // The robot stands still during the grasp; compensate anyway for the motion still in flight.
    Features now_seen = features;
    compensate_self_motion(features, motion_between(pose, history_.newest_pose()), camera_,
                           config_.tag_size_m, now_seen);
    // Only the lateral position and the size judge a moved box: while the arms reach forward the
    // balancing robot pitches to carry their weight, which moves the tag vertically in the image by
    // tens of pixels (2 degrees of pitch are 21 px at 600 px focal length) without the box moving.
    const bool out = !in_tolerance(now_seen.centre_x_px - config_.target_x_px, 0.0,
                                   now_seen.size_px - config_.target_size_px,
                                   config_.box_moved_factor);
    box_moved_count_ = out ? box_moved_count_ + 1 : 0;
  }
}

void PickupController::on_hands_closed() {
  if (phase_ == Phase::grasp) {
    hands_closed_ = true;
    box_moved_count_ = 0;
  }
}

bool PickupController::in_tolerance(double ex, double ey, double es, double factor) const {
  return std::abs(ex) <= factor * config_.tolerance_x_px &&
         std::abs(ey) <= factor * config_.tolerance_y_px &&
         std::abs(es) <= factor * config_.tolerance_size_px;
}

double PickupController::delay_s(int64_t now_us, int64_t reference_us) const {
  // Age of the information, the command's downlink (half the round trip) and the robot's response.
  return static_cast<double>(std::max<int64_t>(0, now_us - reference_us) + rtt_us_ / 2 +
                             config_.robot_response_us) *
         1e-6;
}

bool PickupController::target_moving() const {
  return tracker_.updates() >= 3 && tracker_.velocity_mps().norm() > config_.max_target_speed_mps;
}

PickupController::Estimate PickupController::estimate(int64_t now_us) const {
  Estimate out;
  if (!seen_) return out;
  // Without fresh odometry the robot's own motion cannot be told from the target's: the tracker would
  // take the first for the second and feed it forward, so fall back to the raw detection.
  const bool odometry_fresh =
      !history_.empty() && now_us - history_.newest().time_us <= config_.frame_timeout_us;
  if (!config_.predict || !tracker_.initialised() || !odometry_fresh) {
    out.valid = true;
    out.features = last_visible_;
    out.reference_us = last_visible_.capture_us;
    return out;
  }
  // Bring the target to the newest odometry instant: the robot's own motion since capture is removed
  // by the odometry, the target's by the constant-velocity prediction.
  int64_t reference_us = last_visible_.capture_us;
  if (!history_.empty()) reference_us = std::max(reference_us, history_.newest().time_us);
  RobotPose pose;
  history_.pose_at(reference_us, pose);
  // A target slower than the commit threshold is taken as static: extrapolating a velocity that is
  // mostly noise over the delay would add more error than it removes (docs/ibvs.md, "Prediction").
  const bool moving = target_moving();
  const int64_t predict_to_us = moving ? reference_us : tracker_.last_update_us();
  const Eigen::Vector3d seen = camera_from_world(pose, tracker_.position_at(predict_to_us));
  if (!(seen.z() > 0.05)) return out;
  out.valid = true;
  out.features = features_from_camera_point(seen, camera_, config_.tag_size_m, last_visible_);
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

void PickupController::fail_or_retry(int64_t now_us, Reason why) {
  status_.last_failure = to_string(why);
  if (retries_ < config_.max_retries) {
    ++retries_;
    status_.retries = retries_;
    backoff_since_us_ = now_us;
    backoff_start_pose_ = history_.newest_pose();
    set_phase(Phase::back_off, why);
  } else {
    if (phase_ == Phase::grasp) abort_once_ = true;
    set_phase(Phase::failed, Reason::retries_exhausted);
  }
}

void PickupController::grasp_checks(int64_t now_us) {
  if (box_moved_count_ >= config_.box_moved_frames) {
    fail_or_retry(now_us, Reason::box_moved);
  } else if (now_us - grasp_since_us_ > config_.grasp_timeout_us) {
    fail_or_retry(now_us, Reason::grasp_timeout);
  }
}

bool PickupController::reversed_enough(const RobotPose& start, int64_t since_us, double distance_m,
                                       double speed_mps, int64_t now_us, int64_t slack_us) const {
  const double reversed_m = -motion_between(start, history_.newest_pose()).forward_m;
  // Bounded by time too, in case odometry does not arrive: twice the nominal time, plus the round trip.
  const int64_t limit_us = static_cast<int64_t>(2e6 * distance_m / speed_mps) + rtt_us_ + slack_us;
  return reversed_m >= distance_m || now_us - since_us >= limit_us;
}

PickupCommand PickupController::back_off(int64_t now_us) {
  PickupCommand command;
  if (reversed_enough(backoff_start_pose_, backoff_since_us_, config_.backoff_distance_m,
                      config_.backoff_speed_mps, now_us, 1'000'000)) {
    dwell_count_ = 0;
    box_moved_count_ = 0;
    set_phase(Phase::approach, Reason::centring);
    return command;  // servoing resumes on the next step
  }
  command.linear_mps = static_cast<float>(-config_.backoff_speed_mps);
  command.abort_grasp = true;
  // The step that decided to back off keeps the cause as its reason; later steps say "backing off".
  if (now_us > backoff_since_us_) set_reason(Reason::backing_off);
  return command;
}

double PickupController::predicted_side(int64_t now_us) const {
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

void PickupController::begin_search(int64_t now_us, bool after_occlusion) {
  // Where the tag went: the tracker's prediction for a moving tag, else the last estimate the law
  // used (status_), which includes the prediction.
  const double half = 0.5 * status_.size_px;
  const bool known = status_.size_px > 0 && std::isfinite(status_.size_px) && std::isfinite(status_.centre_x_px);
  const double offset_px = status_.centre_x_px - config_.target_x_px;
  const double predicted = predicted_side(now_us);
  search_yaw_sign_ = predicted;
  bool side_known = predicted != 0;
  if (after_occlusion) {
    search_reverse_ = known && status_.size_px > 0.5 * config_.target_size_px;
    if (!side_known && known && std::abs(offset_px) > config_.tolerance_x_px) {
      search_yaw_sign_ = offset_px < 0 ? 1.0 : -1.0;
      side_known = true;
    }
  } else {
    const bool out_left = known && status_.centre_x_px - half < config_.edge_margin_px;
    const bool out_right = known && status_.centre_x_px + half > camera_.width_px - 1 - config_.edge_margin_px;
    search_reverse_ = known && status_.size_px > config_.search_too_close_factor * config_.target_size_px;
    if (!side_known && out_left != out_right) {
      search_yaw_sign_ = out_left ? 1.0 : -1.0;
      side_known = true;
    }
  }
  if (search_yaw_sign_ == 0) search_yaw_sign_ = 1.0;
  search_since_us_ = now_us;
  search_start_pose_ = history_.newest_pose();
  const bool enabled = config_.search_timeout_us > 0;
  // Vanished mid-image and not predicted elsewhere (an occlusion): wait in place first, then search.
  const bool occluded = !after_occlusion && !side_known && !search_reverse_;
  occlusion_pending_ = enabled && occluded;
  lost_wait_since_us_ = now_us;
  const bool search = enabled && !occluded;
  // Reversing first when the side is unknown: the wider view may show the tag without a turn.
  if (search) begin_turn(now_us, search_reverse_ && !side_known ? 0 : 1);
  set_phase(Phase::lost, search ? Reason::searching : Reason::lost_waiting);
}

void PickupController::begin_turn(int64_t now_us, int stage) {
  search_stage_ = stage;
  search_stage_since_us_ = now_us;
  search_heading_rad_ = history_.newest_pose().heading_rad;
}

PickupCommand PickupController::search(int64_t now_us) {
  PickupCommand command;
  if (status_.reason_code == Reason::lost_waiting && occlusion_pending_ &&
      now_us - lost_wait_since_us_ > config_.occlusion_wait_us) {
    begin_search(now_us, true);
  }
  if (status_.reason_code != Reason::searching) return command;
  if (now_us - search_since_us_ > config_.search_timeout_us) {
    set_reason(Reason::lost_waiting);
    return command;
  }
  if (search_reverse_) {
    if (reversed_enough(search_start_pose_, search_since_us_, config_.search_reverse_m,
                        config_.search_reverse_speed_mps, now_us, 0)) {
      search_reverse_ = false;
    } else {
      command.linear_mps = static_cast<float>(-std::min(config_.search_reverse_speed_mps, config_.max_linear_mps));
    }
  }
  if (search_stage_ == 0) {
    if (search_reverse_) return command;  // reversing only
    begin_turn(now_us, 1);
  }
  // The sweep, by odometry heading, bounded in time in case odometry does not arrive.
  const double rate = std::min(config_.search_yaw_rate_radps, config_.max_yaw_rate_radps);
  const double turned = search_yaw_sign_ * wrap_angle(history_.newest_pose().heading_rad - search_heading_rad_);
  const auto limit_us = [&](double angle) { return static_cast<int64_t>(2e6 * angle / rate) + rtt_us_; };
  if (search_stage_ == 1 && (turned >= config_.search_sweep_rad ||
                             now_us - search_stage_since_us_ >= limit_us(config_.search_sweep_rad))) {
    search_stage_ = 2;
    search_stage_since_us_ = now_us;
  } else if (search_stage_ == 2 && (-turned >= config_.search_sweep_rad ||
                                    now_us - search_stage_since_us_ >= limit_us(2 * config_.search_sweep_rad))) {
    search_stage_ = 3;
    search_stage_since_us_ = now_us;
  }
  const double sign = search_stage_ == 1 ? search_yaw_sign_ : -search_yaw_sign_;
  command.yaw_rate_radps = static_cast<float>(sign * rate);
  return command;
}

PickupCommand PickupController::servo(int64_t now_us, const Estimate& est) {
  PickupCommand command;
  const Features& f = est.features;
  const double ex = f.centre_x_px - config_.target_x_px;
  const double ey = f.centre_y_px - config_.target_y_px;
  const double es = f.size_px - config_.target_size_px;
  status_.centre_x_px = f.centre_x_px;
  status_.centre_y_px = f.centre_y_px;
  status_.size_px = f.size_px;
  status_.error_x_px = ex;
  status_.error_y_px = ey;
  status_.error_size_px = es;
  status_.target_speed_mps = tracker_.initialised() ? tracker_.horizontal_speed_mps() : 0.0;

  const double period_s = 1.0 / config_.rate_hz;
  const double delay = delay_s(now_us, est.reference_us);
  const double lambda =
      config_.schedule_gain ? scheduled_lambda(config_.lambda_per_s, period_s, delay) : config_.lambda_per_s;
  status_.delay_s = delay;
  status_.lambda_used = lambda;

  const bool coasting = newest_frame_capture_us_ > last_visible_.capture_us;

  // Phase transitions (paper: phase 1 -> phase 2 once on the centre line with the target size).
  if (phase_ == Phase::approach && std::abs(ex) <= config_.tolerance_x_px &&
      std::abs(es) <= config_.tolerance_size_px) {
    set_phase(Phase::align_height, Reason::aligning_height);
    dwell_count_ = 0;
  } else if (phase_ == Phase::align_height &&
             (std::abs(ex) > config_.fallback_factor * config_.tolerance_x_px ||
              std::abs(es) > config_.fallback_factor * config_.tolerance_size_px)) {
    set_phase(Phase::approach, Reason::centring);
    dwell_count_ = 0;
  }
  Reason reason = phase_ == Phase::approach ? Reason::centring : Reason::aligning_height;
  if (phase_ == Phase::align_height && in_tolerance(ex, ey, es, config_.commit_fraction) && !coasting) {
    const bool slow = tracker_.updates() >= 3 &&
                      tracker_.horizontal_speed_mps() <= config_.max_target_speed_mps;
    if (slow) {
      ++dwell_count_;
      reason = Reason::dwelling;
      if (dwell_count_ >= config_.dwell_steps) {
        // Phase 3: commit. Zero velocity, grasp requested until the robot reports.
        grasp_since_us_ = now_us;
        box_moved_count_ = 0;
        set_phase(Phase::grasp, Reason::grasp_requested);
        command.grasp = true;
        return command;
      }
    } else {
      dwell_count_ = 0;
      reason = Reason::target_moving;
    }
  } else if (!coasting) {
    dwell_count_ = 0;
  }
  if (coasting) reason = Reason::coasting;
  set_reason(reason);

  const ServoFeatures current{(f.centre_x_px - camera_.cx_px) / camera_.fx_px,
                              (f.centre_y_px - camera_.cy_px) / camera_.fy_px,
                              camera_.fx_px * config_.tag_size_m / f.size_px};
  const ServoFeatures desired{(config_.target_x_px - camera_.cx_px) / camera_.fx_px,
                              (config_.target_y_px - camera_.cy_px) / camera_.fy_px,
                              camera_.fx_px * config_.tag_size_m / config_.target_size_px};
  const Eigen::Vector3d feed_forward = target_feature_rate(current, est.target_velocity_camera);

  const double half = 0.5 * f.size_px;
  const double margin_x = std::min(f.centre_x_px - half, camera_.width_px - 1 - (f.centre_x_px + half));
  const double margin_y = std::min(f.centre_y_px - half, camera_.height_px - 1 - (f.centre_y_px + half));

  RobotVelocity v;
  if (phase_ == Phase::approach) {
    v = servo_velocity(current, desired, lambda, ServoMode::centre_line_and_size, feed_forward);
    // Keep the tag in view vertically: phase 1 borrows phase 2's height rate, weighted up as the tag's
    // box nears the top or bottom edge (0 beyond two margins, 1 at the edge).
    if (config_.edge_margin_px > 0) {
      const double weight = std::clamp(1.0 - margin_y / (2.0 * config_.edge_margin_px), 0.0, 1.0);
      if (weight > 0) {
        v.height_rate_mps =
            weight * servo_velocity(current, desired, lambda, ServoMode::full, feed_forward).height_rate_mps;
      }
    }
  } else {
    v = servo_velocity(current, desired, lambda, ServoMode::full, feed_forward);
  }
  // Slow down forward motion as the tag nears an edge, so it stays in view while yaw and height
  // re-centre it.
  if (config_.edge_margin_px > 0 && v.linear_mps > 0) {
    v.linear_mps *= std::clamp(std::min(margin_x, margin_y) / config_.edge_margin_px, 0.0, 1.0);
  }
  command.linear_mps = static_cast<float>(clamp_abs(v.linear_mps, config_.max_linear_mps));
  command.yaw_rate_radps = static_cast<float>(clamp_abs(v.yaw_rate_radps, config_.max_yaw_rate_radps));
  command.height_rate_mps =
      static_cast<float>(clamp_abs(v.height_rate_mps, config_.max_height_rate_mps));
  return command;
}

PickupCommand PickupController::step(int64_t now_us) {
  ++counters_.steps;
  PickupCommand command;
  if (abort_once_) {
    command.abort_grasp = true;
    abort_once_ = false;
  }
  if (phase_ == Phase::idle || phase_ == Phase::done || phase_ == Phase::failed) return command;
  process_pending();
  status_.elapsed_s = static_cast<double>(now_us - start_us_) * 1e-6;
  status_.retries = retries_;

  if (now_us - start_us_ > config_.pickup_timeout_us) {
    status_.last_failure = to_string(Reason::pickup_timeout);
    command.abort_grasp = phase_ == Phase::grasp || phase_ == Phase::back_off;
    set_phase(Phase::failed, Reason::pickup_timeout);
    return command;
  }

  switch (phase_) {
    case Phase::grasp:
      grasp_checks(now_us);
      if (phase_ == Phase::grasp) {
        command.grasp = true;
        return command;
      }
      command.abort_grasp = true;
      if (phase_ != Phase::back_off) return command;
      [[fallthrough]];
    case Phase::back_off: {
      const bool abort = command.abort_grasp;
      command = back_off(now_us);
      command.abort_grasp = command.abort_grasp || abort;
      return command;
    }
    case Phase::lost:
      if (seen_ && last_visible_.capture_us > lost_since_us_) {
        dwell_count_ = 0;
        set_phase(Phase::approach, Reason::centring);
        break;  // servo below
      }
      if (now_us - newest_frame_capture_us_ > config_.frame_timeout_us) {
        set_reason(Reason::no_frames);  // blind: a search cannot see what it finds
        return command;
      }
      if (status_.reason_code == Reason::no_frames && seen_) begin_search(now_us, false);  // frames are back
      return search(now_us);
    default:
      break;
  }

  // Phases 1 and 2: liveness of the tag first, then the law.
  if (!seen_) {
    if (now_us - start_us_ > config_.coast_us + config_.frame_timeout_us) {
      lost_since_us_ = INT64_MIN;
      set_phase(Phase::lost, Reason::lost_waiting);
    } else {
      set_reason(Reason::waiting_for_tag);
    }
    return command;
  }
  const bool tag_gone = newest_frame_capture_us_ - last_visible_.capture_us > config_.coast_us;
  const bool frames_gone = now_us - newest_frame_capture_us_ > config_.frame_timeout_us;
  if (tag_gone || frames_gone) {
    lost_since_us_ = last_visible_.capture_us;
    dwell_count_ = 0;
    if (frames_gone) {
      tracker_.reset();
      set_phase(Phase::lost, Reason::no_frames);
      return command;
    }
    begin_search(now_us, false);  // before the reset: the tracker predicts where the tag went
    tracker_.reset();
    return search(now_us);
  }
  const Estimate est = estimate(now_us);
  if (!est.valid) {
    set_reason(Reason::bad_estimate);
    return command;
  }
  return servo(now_us, est);
}

}  // namespace fogbot::server::ibvs
