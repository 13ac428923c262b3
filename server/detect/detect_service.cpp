#include "server/detect/detect_service.hpp"

namespace fogbot::server::detect {

DetectService::DetectService(const vision::DetectorConfig& config, std::uint32_t worker_id)
    : pipeline_(config), worker_id_(worker_id) {}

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
  if (!camera_ || !(*camera_ == job.camera)) {
    if (job.camera.problem() != nullptr) {
      ++stats_.bad_camera;
      reply.status = DetectStatus::bad_camera;
      return reply;
    }
    pipeline_.set_camera(job.camera);
    camera_ = job.camera;
  }
  pipeline_.restore_tracking(job.tracking);
  auto result = pipeline_.process(job.frame_id, job.capture_us, job.jpeg);
  if (!result) {
    ++stats_.frames_rejected;
    reply.status = DetectStatus::frame_rejected;
    reply.frame_error = pipeline_.last_error();
    return reply;
  }
  reply.result = std::move(*result);
  reply.tracking = pipeline_.tracking_state();
  return reply;
}

}  // namespace fogbot::server::detect
