#include "server/detect/detect_service.hpp"

#include "server/vision/tag_detector.hpp"

namespace fogbot::server::detect {

DetectService::DetectService(const vision::DetectorConfig& config, std::uint32_t worker_id, std::size_t pipelines)
    : base_(config), decode_table_(vision::hold_decode_table(config)), pipelines_(pipelines), last_settings_(config), worker_id_(worker_id) {
  pipelines_.get(base_, [](const vision::DetectorConfig& c) { return std::make_unique<Slot>(c); });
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
  if (!same_job_settings(wanted, last_settings_)) ++stats_.settings_changes;
  last_settings_ = wanted;
  Slot& slot = *pipelines_.get(wanted, [this](const vision::DetectorConfig& settings) {
    return std::make_unique<Slot>(with_job_settings(base_, settings));
  });
  if (!slot.camera || !(*slot.camera == job.camera)) {
    if (job.camera.problem() != nullptr) {
      ++stats_.bad_camera;
      reply.status = DetectStatus::bad_camera;
      return reply;
    }
    slot.pipeline.set_camera(job.camera);
    slot.camera = job.camera;
  }
  // Every job brings its robot's search state: nothing of the pipeline's last robot is used.
  slot.pipeline.restore_tracking(job.tracking);
  auto result = slot.pipeline.process(job.frame_id, job.capture_us, job.jpeg);
  if (!result) {
    ++stats_.frames_rejected;
    reply.status = DetectStatus::frame_rejected;
    reply.frame_error = slot.pipeline.last_error();
    return reply;
  }
  reply.result = std::move(*result);
  reply.tracking = slot.pipeline.tracking_state();
  return reply;
}

}  // namespace fogbot::server::detect
