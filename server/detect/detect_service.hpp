#pragma once
// What a detection worker does with one job: the server's own pipeline (vision::FramePipeline, ROI
// tracking included) on the job's frame, with the job's camera model and search state, and the reply
// with the detections and the search state after the frame. Because the state travels with the
// frame, a robot's frames may go to any worker in any order of workers and are searched exactly as
// the robot's own node would have searched them (tests/server/detect/detect_service_test.cpp). A job
// that carries its node's detector settings is searched with them (the worker's own configuration
// keeps its threads and input bounds); one that carries none (a version 1 job) with the worker's.
// Synchronous; the caller owns the thread. Timings use std::chrono::steady_clock (in FramePipeline).
#include <cstdint>
#include <optional>

#include "server/detect/detect_job.hpp"
#include "server/vision/detector_config.hpp"
#include "server/vision/frame_pipeline.hpp"

namespace fogbot::server::detect {

class DetectService {
 public:
  struct Stats {
    std::uint64_t jobs = 0;
    std::uint64_t frames_rejected = 0;
    std::uint64_t bad_camera = 0;
    /// Times the pipeline was rebuilt because a job's detector settings differed from the last.
    std::uint64_t settings_changes = 0;
  };

  /// Validates config (std::invalid_argument). worker_id goes into every reply.
  DetectService(const vision::DetectorConfig& config, std::uint32_t worker_id);

  /// Detects in the job's frame. Never throws on bad input: a frame the pipeline refuses or a
  /// camera model that is unusable is a reply with that status and the job's search state.
  DetectReply run(const DetectJob& job);

  [[nodiscard]] const Stats& stats() const { return stats_; }

 private:
  vision::DetectorConfig base_;     // the worker's own configuration
  vision::DetectorConfig current_;  // the pipeline's
  std::optional<vision::FramePipeline> pipeline_;
  std::uint32_t worker_id_;
  std::optional<camera::CameraModel> camera_;  // the model the pipeline has (set_camera is not free)
  Stats stats_;
};

}  // namespace fogbot::server::detect
