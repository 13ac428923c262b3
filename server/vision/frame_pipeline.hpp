#pragma once
// One camera frame in, one DetectionResult out: bounds checks, JPEG decode, and the search strategy
// (ROI around the tracked tags, decimated full frame when a tag is lost, full-resolution bands to
// acquire far tags). Synchronous; the DetectionWorker runs it on its own thread, the benchmark calls
// it directly. Timings use std::chrono::steady_clock (this is an adapter, not pure logic).
#include <cstdint>
#include <optional>
#include <span>

#include <opencv2/core.hpp>

#include "server/vision/detection_types.hpp"
#include "server/vision/detector_config.hpp"
#include "server/vision/roi_tracker.hpp"
#include "server/vision/tag_detector.hpp"

namespace fogbot::server::vision {

/// Why a frame produced no result.
enum class FrameError : uint8_t {
  none = 0,
  empty,           // no bytes
  too_large,       // more than max_jpeg_bytes
  not_jpeg,        // no SOI/SOFn/EOI structure (also truncated streams)
  bad_dimensions,  // header dimensions zero or beyond max_width_px / max_height_px
  decode_failed,   // OpenCV refused it, or decoded to another size than the header says
};
const char* to_string(FrameError error);

/// What the search carries from one frame to the next: the ROI tracks, the frame size they are in
/// (a change of size resets them), and the counters of the periodic full search and the acquisition
/// bands. Plain data, so that a robot's detection can continue on another worker or in another process.
struct TrackingState {
  RoiTrackerState tracker;
  cv::Size frame_size{0, 0};
  int frames_since_full = 0;
  int next_band = 0;
};

/// Moves the search state's times (its tracker's: shift_times of RoiTrackerState) by delta_us.
inline void shift_times(TrackingState& state, int64_t delta_us) { shift_times(state.tracker, delta_us); }

class FramePipeline {
 public:
  struct Stats {
    uint64_t frames = 0;         // process() calls
    uint64_t decode_errors = 0;  // frames rejected with a FrameError
    uint64_t roi_frames = 0;     // frames searched through the ROI first
    uint64_t full_fallbacks = 0; // ROI searches that missed a tracked tag
    uint64_t full_searches = 0;  // decimated full-frame searches (including fallbacks)
    uint64_t band_searches = 0;  // full-resolution acquisition bands
    uint64_t tags_truncated = 0; // detections beyond max_tags_per_frame
  };

  /// Validates config (std::invalid_argument).
  explicit FramePipeline(const DetectorConfig& config);

  /// Decodes and searches one frame. Nothing (and last_error() says why, stats().decode_errors
  /// counts it) when the bytes are not an acceptable JPEG. Never throws on bad input.
  std::optional<DetectionResult> process(uint32_t frame_id, int64_t capture_us, std::span<const uint8_t> jpeg);

  /// The search on an already decoded grey frame (CV_8UC1). decode_ms is 0.
  DetectionResult process_gray(uint32_t frame_id, int64_t capture_us, const cv::Mat& gray);

  FrameError last_error() const { return last_error_; }
  const Stats& stats() const { return stats_; }
  const RoiTracker& tracker() const { return tracker_; }
  /// Forgets the tracks (next frame is a full search).
  void reset_tracking();
  /// A snapshot of the search state, and its restoration: restored, the next frame is searched as
  /// it would have been by the pipeline the snapshot came from.
  TrackingState tracking_state() const;
  void restore_tracking(const TrackingState& state);

 private:
  DetectionResult search(uint32_t frame_id, int64_t capture_us, const cv::Mat& gray);
  std::optional<cv::Mat> decode(std::span<const uint8_t> jpeg);

  DetectorConfig config_;
  TagDetector detector_;
  RoiTracker tracker_;
  Stats stats_;
  FrameError last_error_ = FrameError::none;
  cv::Size last_size_{0, 0};
  int frames_since_full_ = 0;
  int next_band_ = 0;
};

}  // namespace fogbot::server::vision
