#include "server/detect/detect_service.hpp"

namespace fogbot::server::detect {

DetectService::DetectService(const vision::DetectorConfig& config, std::uint32_t worker_id)
    : base_(config), current_(config), worker_id_(worker_id) {
  pipeline_.emplace(config);
}

DetectReply DetectService::run(const DetectJob& job) {
  ++stats_.jobs;
  DetectReply reply;
  reply.node_id = job.node_id;
  reply.job_id = job.job_id;
  reply.robot_id = job.robot_id;
  reply.worker_id = worker_id_;
  reply.result.frame_id = job.frame_id;
  reply.result.capture_us = job.capture_us;
  reply.tracking = job.tracking;
  // The job's node's settings (validated by the decoder), or the worker's own for a job with none.
  const vision::DetectorConfig& wanted = job.detector ? *job.detector : base_;
  if (!same_job_settings(wanted, current_)) {
    current_ = with_job_settings(base_, wanted);
    pipeline_.emplace(current_);
    camera_.reset();  // the new pipeline has no camera yet
    ++stats_.settings_changes;
  }
  if (!camera_ || !(*camera_ == job.camera)) {
    if (job.camera.problem() != nullptr) {
      ++stats_.bad_camera;
      reply.status = DetectStatus::bad_camera;
      return reply;
    }
    pipeline_->set_camera(job.camera);
    camera_ = job.camera;
  }
  pipeline_->restore_tracking(job.tracking);
  auto result = pipeline_->process(job.frame_id, job.capture_us, job.jpeg);
  if (!result) {
    ++stats_.frames_rejected;
    reply.status = DetectStatus::frame_rejected;
    reply.frame_error = pipeline_->last_error();
    return reply;
  }
  reply.result = std::move(*result);
  reply.tracking = pipeline_->tracking_state();
  return reply;
}

}  // namespace fogbot::server::detect
