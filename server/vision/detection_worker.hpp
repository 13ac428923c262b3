#pragma once
// Runs a FramePipeline on its own thread so that the network thread only hands over bytes. One frame
// may wait; a newer frame replaces it (counted as dropped), because a detection of an old frame is of
// no use to a visual servo. Results are fetched by polling; the newest unfetched result wins too.
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "server/vision/detection_types.hpp"
#include "server/vision/detector_config.hpp"
#include "server/vision/frame_pipeline.hpp"
#include "server/vision/latest_slot.hpp"
#include "server/vision/thread_priority.hpp"

namespace fogbot::server::vision {

class DetectionWorker {
 public:
  struct Stats {
    uint64_t submitted = 0;
    uint64_t dropped = 0;         // pending frames replaced by a newer one before processing
    uint64_t rejected = 0;        // frames over max_jpeg_bytes, refused in submit() (not queued)
    uint64_t processed = 0;       // frames the pipeline ran on (including decode errors)
    uint64_t decode_errors = 0;   // processed frames that were not acceptable JPEG
    uint64_t results_overwritten = 0;  // results replaced before take_result() fetched them
  };

  /// Validates config (std::invalid_argument) and starts the thread, named "fogbot-detect" and run
  /// at `priority` (the server runs it below its network thread: docs/design.md, Threads).
  explicit DetectionWorker(const DetectorConfig& config, ThreadPriority priority = ThreadPriority::normal);
  /// Stops and joins the thread; a pending frame is discarded.
  ~DetectionWorker();
  DetectionWorker(const DetectionWorker&) = delete;
  DetectionWorker& operator=(const DetectionWorker&) = delete;

  /// Never blocks on detection: takes the lock only to swap the pending frame.
  void submit(uint32_t frame_id, int64_t capture_us, std::vector<uint8_t> jpeg);

  /// The newest finished result not yet taken, or nothing.
  std::optional<DetectionResult> take_result();

  /// Like take_result(), but waits up to timeout for one (for tests and simple callers).
  std::optional<DetectionResult> wait_result(std::chrono::milliseconds timeout);

  /// Waits until no frame is pending or in progress, up to timeout. True when idle.
  bool wait_idle(std::chrono::milliseconds timeout);

  /// The search state after the last frame processed (or the last restore_tracking), so that the
  /// robot's tracking can be handed to another worker or process. Never waits for a detection.
  TrackingState tracking_state() const;
  /// Continues from a snapshot: applied by the worker thread before it searches its next frame.
  void restore_tracking(TrackingState state);

  /// The robot camera's model, applied by the worker thread before its next frame (results carry
  /// undistorted tag geometry in it: FramePipeline::set_camera). Validates (std::invalid_argument).
  void set_camera(const camera::CameraModel& model);

  Stats stats() const;
  /// False when the kernel refused `priority` (the thread then runs at normal priority).
  bool priority_applied() const;

 private:
  struct Job {
    uint32_t frame_id = 0;
    int64_t capture_us = 0;
    std::vector<uint8_t> jpeg;
    std::chrono::steady_clock::time_point submitted_at;
  };

  void run(ThreadPriority priority);

  FramePipeline pipeline_;  // used only by the worker thread after construction
  const std::size_t max_jpeg_bytes_;
  mutable std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable result_ready_;
  LatestSlot<Job> pending_;
  LatestSlot<DetectionResult> results_;
  TrackingState tracking_;                  // published by the worker after each frame
  std::optional<TrackingState> restore_;    // taken by the worker before its next frame
  std::optional<camera::CameraModel> camera_;  // likewise
  Stats stats_;
  bool busy_ = false;
  bool priority_applied_ = false;
  bool stop_ = false;
  std::thread thread_;  // last: started after everything it uses exists
};

}  // namespace fogbot::server::vision
