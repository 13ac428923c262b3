#include "server/ibvs/pickup_controller.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

namespace fogbot::server::ibvs {
namespace {

// Validates before any unit is built from the config, so a bad field is reported by name.
const PickupConfig& validated(const PickupConfig& config, const CameraModel& camera) {
  validate(config, camera);
  return config;
}

}  // namespace

PickupController::PickupController(const PickupConfig& config, const CameraModel& camera)
    : config_(validated(config, camera)),
      camera_(camera),
      estimator_(config_, camera_),
      law_(config_, camera_),
      grasp_(config_, camera_),
      search_(config_, camera_) {
  rtt_us_ = config_.default_round_trip_us;
  status_.target_size_px = config_.target_size_px;
  set_phase(Phase::idle, Reason::not_started);
}

void PickupController::set_reason(Reason reason) {
  status_.reason_code = reason;
  status_.reason = to_string(reason);
}

void PickupController::set_phase(Phase phase, Reason reason) {
  phase_ = phase;
  status_.phase = phase;
  set_reason(reason);
}

void PickupController::start(int64_t now_us, int tag_id) {
  if (phase_ == Phase::grasp || phase_ == Phase::back_off) grasp_.request_abort();
  start_us_ = now_us;
  pending_count_ = 0;
  newest_arrived_capture_us_ = INT64_MIN;
  estimator_.forget_target();
  locked_tag_id_ = tag_id >= 0 ? tag_id : config_.target_tag_id;
  newest_frame_capture_us_ = now_us;
  lost_since_us_ = INT64_MIN;
  search_.wait();
  law_.restart();
  grasp_.restart();
  status_ = PickupStatus{};
  status_.target_size_px = config_.target_size_px;
  status_.tag_id = locked_tag_id_;
  set_phase(Phase::approach, Reason::waiting_for_tag);
}

void PickupController::cancel(int64_t now_us) {
  if (phase_ == Phase::grasp || phase_ == Phase::back_off) grasp_.request_abort();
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
  if (!estimator_.add_motion(motion)) ++counters_.motion_rejected;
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

void PickupController::on_hands_closed() {
  if (phase_ == Phase::grasp) grasp_.on_hands_closed();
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

  RobotPose capture_pose;
  const PoseLookup lookup = estimator_.add_sighting(features, capture_pose);
  if (lookup == PoseLookup::clamped_old || lookup == PoseLookup::clamped_new) {
    ++counters_.pose_not_covered;
  }
  if (phase_ == Phase::grasp) grasp_.on_sighting(features, capture_pose, estimator_.newest_pose());
}

void PickupController::fail_or_retry(int64_t now_us, Reason why) {
  status_.last_failure = to_string(why);
  status_.last_failure_code = why;
  if (grasp_.retry(now_us, estimator_.newest_pose())) {
    status_.retries = grasp_.retries();
    set_phase(Phase::back_off, why);
  } else {
    set_phase(Phase::failed, Reason::retries_exhausted);
  }
}

void PickupController::begin_search(int64_t now_us, bool after_occlusion) {
  // The last estimate the law used (status_) includes the prediction; the tracker's own prediction
  // says where a moving tag went since.
  const SearchClue clue{status_.size_px, status_.centre_x_px, estimator_.predicted_side(now_us)};
  search_.begin(now_us, clue, after_occlusion, estimator_.newest_pose());
  set_phase(Phase::lost, search_.reason());
}

PickupCommand PickupController::search_step(int64_t now_us) {
  if (search_.occlusion_wait_over(now_us)) begin_search(now_us, true);
  // The tag's last known place lets the search drive back in front of it (a static tag's only).
  const PickupCommand command = search_.step(now_us, estimator_.newest_pose(), rtt_us_, estimator_.tag_place());
  if (search_.not_found()) {
    // The scan for a tag never seen is over: the pickup ends with the reason, never waits silently.
    status_.last_failure = to_string(Reason::tag_not_found);
    status_.last_failure_code = Reason::tag_not_found;
    set_phase(Phase::failed, Reason::tag_not_found);
    return PickupCommand{};
  }
  set_reason(search_.reason());
  return command;
}

PickupCommand PickupController::step(int64_t now_us) {
  ++counters_.steps;
  // A pending abort (a restart or cancel during a grasp, or retries exhausted) goes out once on
  // whatever command this step returns: the robot may still be running that grasp.
  const bool abort_pending = grasp_.take_abort();
  PickupCommand command = step_phases(now_us);
  command.abort_grasp = command.abort_grasp || abort_pending;
  return command;
}

PickupCommand PickupController::step_phases(int64_t now_us) {
  PickupCommand command;
  if (phase_ == Phase::idle || phase_ == Phase::done || phase_ == Phase::failed) return command;
  process_pending();
  status_.elapsed_s = static_cast<double>(now_us - start_us_) * 1e-6;
  status_.retries = grasp_.retries();

  if (now_us - start_us_ > config_.pickup_timeout_us) {
    status_.last_failure = to_string(Reason::pickup_timeout);
    status_.last_failure_code = Reason::pickup_timeout;
    command.abort_grasp = phase_ == Phase::grasp || phase_ == Phase::back_off;
    set_phase(Phase::failed, Reason::pickup_timeout);
    return command;
  }

  switch (phase_) {
    case Phase::grasp:
      if (const std::optional<Reason> why = grasp_.check(now_us)) fail_or_retry(now_us, *why);
      if (phase_ == Phase::grasp) {
        command.grasp = true;
        return command;
      }
      command.abort_grasp = true;
      if (phase_ != Phase::back_off) return command;
      [[fallthrough]];
    case Phase::back_off: {
      const GraspSupervisor::BackOffStep back_off =
          grasp_.back_off(now_us, estimator_.newest_pose(), rtt_us_);
      const bool abort = command.abort_grasp;
      command = back_off.command;
      command.abort_grasp = command.abort_grasp || abort;
      if (back_off.finished) {
        law_.restart();
        set_phase(Phase::approach, Reason::centring);  // servoing resumes on the next step
      } else if (!back_off.first_step) {
        // The step that decided to back off keeps the cause as its reason.
        set_reason(Reason::backing_off);
      }
      return command;
    }
    case Phase::lost:
      if (estimator_.has_sighting() && estimator_.last_sighting().capture_us > lost_since_us_) {
        law_.restart();
        set_phase(Phase::approach, Reason::centring);
        break;  // servo below
      }
      if (now_us - newest_frame_capture_us_ > config_.frame_timeout_us) {
        search_.blind();  // a search cannot see what it finds
        set_reason(search_.reason());
        return command;
      }
      if (search_.blind_now()) {  // frames are back
        if (estimator_.has_sighting()) {
          begin_search(now_us, false);
        } else {
          search_.scan(now_us, estimator_.newest_pose(), first_scan_us());
        }
      }
      return search_step(now_us);
    default:
      break;
  }
  return servo(now_us);
}

PickupCommand PickupController::servo(int64_t now_us) {
  // Phases 1 and 2: liveness of the tag first, then the law.
  if (!estimator_.has_sighting()) {
    if (now_us - start_us_ > config_.coast_us + config_.frame_timeout_us) {
      // Never seen since the start: scan for it (searching off: wait).
      lost_since_us_ = INT64_MIN;
      search_.scan(now_us, estimator_.newest_pose(), now_us);
      set_phase(Phase::lost, search_.reason());
      return search_step(now_us);
    } else {
      set_reason(Reason::waiting_for_tag);
    }
    return PickupCommand{};
  }
  const int64_t sighting_us = estimator_.last_sighting().capture_us;
  const bool tag_gone = newest_frame_capture_us_ - sighting_us > config_.coast_us;
  const bool frames_gone = now_us - newest_frame_capture_us_ > config_.frame_timeout_us;
  if (tag_gone || frames_gone) {
    lost_since_us_ = sighting_us;
    law_.restart();
    if (frames_gone) {
      estimator_.reset_tracker();
      search_.blind();
      set_phase(Phase::lost, search_.reason());
      return PickupCommand{};
    }
    begin_search(now_us, false);  // before the reset: the tracker predicts where the tag went
    estimator_.reset_tracker();
    return search_step(now_us);
  }
  const TargetEstimate estimate = estimator_.estimate(now_us);
  if (!estimate.valid) {
    set_reason(Reason::bad_estimate);
    return PickupCommand{};
  }
  const Features& f = estimate.features;
  status_.centre_x_px = f.centre_x_px;
  status_.centre_y_px = f.centre_y_px;
  status_.size_px = f.size_px;
  status_.target_speed_mps = estimator_.target_speed_mps();
  status_.delay_s = estimator_.delay_s(now_us, estimate.reference_us, rtt_us_);

  ThreePhaseLaw::Input input;
  input.phase = phase_;
  input.features = f;
  input.target_velocity_camera = estimate.target_velocity_camera;
  input.delay_s = status_.delay_s;
  // Frames came after the last sighting: the estimate is a prediction ("coasting").
  input.coasting = newest_frame_capture_us_ > sighting_us;
  input.target_slow = estimator_.target_slow();
  input.target_speed_mps = status_.target_speed_mps;
  const ThreePhaseLaw::Output out = law_.step(input);
  status_.error_x_px = out.error_x_px;
  status_.error_y_px = out.error_y_px;
  status_.error_size_px = out.error_size_px;
  status_.lambda_used = out.lambda_per_s;
  status_.steer_x_px = out.steer_x_px;
  if (out.phase == Phase::grasp) grasp_.commit(now_us);
  set_phase(out.phase, out.reason);
  return out.command;
}

}  // namespace fogbot::server::ibvs
