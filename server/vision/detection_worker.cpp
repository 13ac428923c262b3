#include "server/vision/detection_worker.hpp"

#include <utility>

namespace fogbot::server::vision {

DetectionWorker::DetectionWorker(const DetectorConfig& config, ThreadPriority priority)
    : pipeline_(config), max_jpeg_bytes_(config.max_jpeg_bytes), thread_([this, priority] { run(priority); }) {}

DetectionWorker::~DetectionWorker() {
  {
    const std::lock_guard lock(mutex_);
    stop_ = true;
  }
  work_ready_.notify_all();
  thread_.join();
}

void DetectionWorker::submit(uint32_t frame_id, int64_t capture_us, std::vector<uint8_t> jpeg) {
  const auto now = std::chrono::steady_clock::now();
  {
    const std::lock_guard lock(mutex_);
    ++stats_.submitted;
    // Refused here, so that memory stays bounded by two frames (pending and in progress).
    if (jpeg.size() > max_jpeg_bytes_) {
      ++stats_.rejected;
      return;
    }
    if (pending_.put(Job{frame_id, capture_us, std::move(jpeg), now})) ++stats_.dropped;
  }
  work_ready_.notify_one();
}

std::optional<DetectionResult> DetectionWorker::take_result() {
  const std::lock_guard lock(mutex_);
  return results_.take();
}

std::optional<DetectionResult> DetectionWorker::wait_result(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  result_ready_.wait_for(lock, timeout, [this] { return !results_.empty(); });
  return results_.take();
}

bool DetectionWorker::wait_idle(std::chrono::milliseconds timeout) {
  std::unique_lock lock(mutex_);
  return result_ready_.wait_for(lock, timeout, [this] { return pending_.empty() && !busy_; });
}

TrackingState DetectionWorker::tracking_state() const {
  const std::lock_guard lock(mutex_);
  return tracking_;
}

void DetectionWorker::restore_tracking(TrackingState state) {
  const std::lock_guard lock(mutex_);
  tracking_ = state;
  restore_ = std::move(state);
}

void DetectionWorker::set_camera(const camera::CameraModel& model) {
  model.validate();
  const std::lock_guard lock(mutex_);
  camera_ = model;
}

DetectionWorker::Stats DetectionWorker::stats() const {
  const std::lock_guard lock(mutex_);
  return stats_;
}

bool DetectionWorker::priority_applied() const {
  const std::lock_guard lock(mutex_);
  return priority_applied_;
}

void DetectionWorker::run(ThreadPriority priority) {
  name_this_thread("fogbot-detect");
  const bool applied = apply_to_this_thread(priority);
  {
    const std::lock_guard lock(mutex_);
    priority_applied_ = applied;
  }
  for (;;) {
    std::optional<Job> job;
    std::optional<TrackingState> restore;
    std::optional<camera::CameraModel> camera;
    {
      std::unique_lock lock(mutex_);
      work_ready_.wait(lock, [this] { return stop_ || !pending_.empty(); });
      if (stop_) return;
      job = pending_.take();
      restore = std::move(restore_);
      restore_.reset();
      camera = std::move(camera_);
      camera_.reset();
      busy_ = true;
    }
    if (camera) pipeline_.set_camera(*camera);
    if (restore) pipeline_.restore_tracking(*restore);
    const auto started = std::chrono::steady_clock::now();
    std::optional<DetectionResult> result = pipeline_.process(job->frame_id, job->capture_us, job->jpeg);
    if (result) {
      result->timings.queue_ms = std::chrono::duration<double, std::milli>(started - job->submitted_at).count();
    }
    TrackingState after = pipeline_.tracking_state();
    {
      const std::lock_guard lock(mutex_);
      ++stats_.processed;
      if (!result) ++stats_.decode_errors;
      // A restore that arrived during this frame is what the next frame starts from.
      tracking_ = restore_ ? *restore_ : std::move(after);
      if (result && results_.put(std::move(*result))) ++stats_.results_overwritten;
      busy_ = false;
    }
    // Woken for results and for idleness alike.
    result_ready_.notify_all();
  }
}

}  // namespace fogbot::server::vision
