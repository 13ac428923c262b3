#include "server/ibvs/grasp_supervisor.hpp"

#include "server/ibvs/reverse_by_odometry.hpp"

namespace fogbot::server::ibvs {

GraspSupervisor::GraspSupervisor(const PickupConfig& config, const CameraModel& camera)
    : config_(config), camera_(camera) {}

void GraspSupervisor::restart() {
  retries_ = 0;
  box_moved_count_ = 0;
}

void GraspSupervisor::commit(int64_t now_us) {
  grasp_since_us_ = now_us;
  box_moved_count_ = 0;
  hands_closed_ = false;
}

void GraspSupervisor::on_sighting(const Features& features, const RobotPose& capture_pose,
                                  const RobotPose& newest_pose) {
  if (hands_closed_ || features.capture_us < grasp_since_us_) return;
  // The robot stands still during the grasp; compensate anyway for the motion still in flight.
  Features now_seen = features;
  compensate_self_motion(features, motion_between(capture_pose, newest_pose), camera_,
                         config_.tag_size_m, now_seen);
  // Only the lateral position and the size judge a moved box: while the arms reach forward the
  // balancing robot pitches to carry their weight, which moves the tag vertically in the image by
  // tens of pixels (2 degrees of pitch are 21 px at 600 px focal length) without the box moving.
  const bool out = !within_tolerance(config_, now_seen.centre_x_px - config_.target_x_px, 0.0,
                                     now_seen.size_px - config_.target_size_px,
                                     config_.box_moved_factor);
  box_moved_count_ = out ? box_moved_count_ + 1 : 0;
}

void GraspSupervisor::on_hands_closed() {
  hands_closed_ = true;
  box_moved_count_ = 0;
}

std::optional<Reason> GraspSupervisor::check(int64_t now_us) const {
  if (box_moved_count_ >= config_.box_moved_frames) return Reason::box_moved;
  if (now_us - grasp_since_us_ > config_.grasp_timeout_us) return Reason::grasp_timeout;
  return std::nullopt;
}

bool GraspSupervisor::retry(int64_t now_us, const RobotPose& pose) {
  if (retries_ < config_.max_retries) {
    ++retries_;
    backoff_since_us_ = now_us;
    backoff_start_pose_ = pose;
    return true;
  }
  abort_once_ = true;  // the robot may still be running the failed grasp
  return false;
}

GraspSupervisor::BackOffStep GraspSupervisor::back_off(int64_t now_us, const RobotPose& pose,
                                                       int64_t round_trip_us) {
  BackOffStep step;
  if (reversed_enough(backoff_start_pose_, backoff_since_us_, pose, now_us, config_.backoff_distance_m,
                      config_.backoff_speed_mps, round_trip_us, 1'000'000)) {
    box_moved_count_ = 0;
    step.finished = true;
    return step;  // servoing resumes on the next step
  }
  step.command.linear_mps = static_cast<float>(-config_.backoff_speed_mps);
  step.command.abort_grasp = true;
  step.first_step = now_us <= backoff_since_us_;
  return step;
}

GraspSupervisor::State GraspSupervisor::state() const {
  return State{retries_, grasp_since_us_, box_moved_count_, hands_closed_, backoff_since_us_, backoff_start_pose_,
               abort_once_};
}

void GraspSupervisor::restore(const State& state) {
  retries_ = state.retries;
  grasp_since_us_ = state.grasp_since_us;
  box_moved_count_ = state.box_moved_count;
  hands_closed_ = state.hands_closed;
  backoff_since_us_ = state.backoff_since_us;
  backoff_start_pose_ = state.backoff_start_pose;
  abort_once_ = state.abort_once;
}

void shift_times(GraspSupervisor::State& state, int64_t delta_us) {
  state.grasp_since_us += delta_us;
  state.backoff_since_us += delta_us;
}

bool GraspSupervisor::take_abort() {
  const bool abort = abort_once_;
  abort_once_ = false;
  return abort;
}

}  // namespace fogbot::server::ibvs
