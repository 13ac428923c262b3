#pragma once
// What a detection worker does with one job: the server's own pipeline (vision::FramePipeline, ROI
// tracking included) on the job's frame, with the job's camera model and search state, and the reply
// with the detections and the search state after the frame. Because the state travels with the
// frame, a robot's frames may go to any worker in any order of workers and are searched exactly as
// the robot's own node would have searched them (tests/server/detect/detect_service_test.cpp). A job
// that carries its node's detector settings is searched with them (the worker's own configuration
// keeps its threads and input bounds); one that carries none (a version 1 job) with the worker's.
// A pipeline is kept per settings (SettingsCache, `pipelines` of them, least recently used dropped),
// so nodes of different settings sharing the worker cost it one build per settings, not one per
// change; the job's own search state is restored into the pipeline before every frame, so a cached
// pipeline carries nothing from one robot's frames to another's.
// Synchronous; the caller owns the thread. Timings use std::chrono::steady_clock (in FramePipeline).
#include <cstdint>
#include <memory>
#include <optional>

#include "server/detect/detect_job.hpp"
#include "server/detect/settings_cache.hpp"
#include "server/vision/detector_config.hpp"
#include "server/vision/frame_pipeline.hpp"

namespace fogbot::server::detect {

class DetectService {
 public:
  struct Stats {
    std::uint64_t jobs = 0;
    std::uint64_t frames_rejected = 0;
    std::uint64_t bad_camera = 0;
    /// Jobs whose detector settings differed from the previous job's (the first job's: from the
    /// worker's own). A change costs a pipeline build only when the cache does not hold them.
    std::uint64_t settings_changes = 0;
  };

  /// Validates config and pipelines (1..kMaxCachedSettings; std::invalid_argument). worker_id goes
  /// into every reply. The pipeline of the worker's own settings is built here, and libapriltag's
  /// decode table of its family and hamming is held for the service's life (vision::hold_decode_table),
  /// so a pipeline of other settings with the same hamming builds no table.
  DetectService(const vision::DetectorConfig& config, std::uint32_t worker_id, std::size_t pipelines = 4);

  /// Detects in the job's frame. Never throws on bad input: a frame the pipeline refuses or a
  /// camera model that is unusable is a reply with that status and the job's search state.
  DetectReply run(const DetectJob& job);

  [[nodiscard]] const Stats& stats() const { return stats_; }
  /// The pipelines' cache: hits, built (the worker's own settings' at construction included), evicted.
  [[nodiscard]] const SettingsCacheStats& pipeline_stats() const { return pipelines_.stats(); }
  [[nodiscard]] std::size_t pipelines_cached() const { return pipelines_.size(); }

 private:
  struct Slot {
    explicit Slot(const vision::DetectorConfig& config) : pipeline(config) {}
    vision::FramePipeline pipeline;
    std::optional<camera::CameraModel> camera;  // the model this pipeline has (set_camera is not free)
  };
  vision::DetectorConfig base_;  // the worker's own configuration
  std::shared_ptr<const void> decode_table_;
  SettingsCache<std::unique_ptr<Slot>> pipelines_;
  vision::DetectorConfig last_settings_;  // the previous job's (at first, the worker's own)
  std::uint32_t worker_id_;
  Stats stats_;
};

}  // namespace fogbot::server::detect
