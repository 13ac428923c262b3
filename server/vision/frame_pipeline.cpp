#include "server/vision/frame_pipeline.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <opencv2/imgcodecs.hpp>

#include "server/vision/jpeg_probe.hpp"

namespace fogbot::server::vision {

namespace {

using Clock = std::chrono::steady_clock;

double elapsed_ms(Clock::time_point from, Clock::time_point to) {
  return std::chrono::duration<double, std::milli>(to - from).count();
}

RoiTrackerConfig tracker_config(const DetectorConfig& config) {
  config.validate();
  RoiTrackerConfig tracker;
  tracker.margin_fraction = config.roi_margin_fraction;
  tracker.min_margin_px = config.roi_min_margin_px;
  tracker.max_age_us = config.track_max_age_us;
  tracker.max_missed_updates = config.track_max_missed_frames;
  tracker.max_jump_sizes = config.track_max_jump_sizes;
  tracker.max_tracks = config.max_tags_per_frame;
  return tracker;
}

bool contains_id(const std::vector<TagDetection>& tags, int id) {
  return std::any_of(tags.begin(), tags.end(), [id](const TagDetection& t) { return t.id == id; });
}

// Adds the detections of more whose id is not yet in tags.
void merge(std::vector<TagDetection>& tags, const std::vector<TagDetection>& more) {
  for (const auto& tag : more) {
    if (!contains_id(tags, tag.id)) tags.push_back(tag);
  }
}

}  // namespace

const char* to_string(FrameError error) {
  switch (error) {
    case FrameError::none: return "none";
    case FrameError::empty: return "empty";
    case FrameError::too_large: return "too_large";
    case FrameError::not_jpeg: return "not_jpeg";
    case FrameError::bad_dimensions: return "bad_dimensions";
    case FrameError::decode_failed: return "decode_failed";
  }
  return "unknown";
}

FramePipeline::FramePipeline(const DetectorConfig& config)
    : config_(config), detector_(config), tracker_(tracker_config(config)) {}

void FramePipeline::set_camera(const camera::CameraModel& model) {
  undistortion_ = CornerUndistortion(model);
  if (model.width_px != last_size_.width || model.height_px != last_size_.height) reset_tracking();
}

void FramePipeline::reset_tracking() {
  tracker_.reset();
  frames_since_full_ = 0;
}

TrackingState FramePipeline::tracking_state() const {
  return TrackingState{tracker_.state(), last_size_, frames_since_full_, next_band_};
}

void FramePipeline::restore_tracking(const TrackingState& state) {
  tracker_.restore(state.tracker);
  last_size_ = state.frame_size;
  frames_since_full_ = std::max(0, state.frames_since_full);
  next_band_ = std::max(0, state.next_band);
}

std::optional<cv::Mat> FramePipeline::decode(std::span<const uint8_t> jpeg) {
  last_error_ = FrameError::none;
  if (jpeg.empty()) {
    last_error_ = FrameError::empty;
  } else if (jpeg.size() > config_.max_jpeg_bytes) {
    last_error_ = FrameError::too_large;
  }
  std::optional<JpegInfo> info;
  if (last_error_ == FrameError::none) {
    info = probe_jpeg(jpeg);
    if (!info) last_error_ = FrameError::not_jpeg;
  }
  if (last_error_ == FrameError::none &&
      (info->width_px > config_.max_width_px || info->height_px > config_.max_height_px)) {
    last_error_ = FrameError::bad_dimensions;
  }
  cv::Mat gray;
  if (last_error_ == FrameError::none) {
    try {
      // A read-only view of the caller's bytes (imdecode does not write its input).
      const cv::Mat encoded(1, static_cast<int>(jpeg.size()), CV_8UC1, const_cast<uint8_t*>(jpeg.data()));
      gray = cv::imdecode(encoded, cv::IMREAD_GRAYSCALE);
    } catch (const cv::Exception&) {
      gray.release();  // OpenCV reports some malformed streams by exception: a value here
    }
    if (gray.empty() || gray.type() != CV_8UC1 || gray.cols != info->width_px || gray.rows != info->height_px) {
      last_error_ = FrameError::decode_failed;
    }
  }
  if (last_error_ != FrameError::none) {
    ++stats_.decode_errors;
    return std::nullopt;
  }
  return gray;
}

std::optional<DetectionResult> FramePipeline::process(uint32_t frame_id, int64_t capture_us,
                                                      std::span<const uint8_t> jpeg) {
  const auto start = Clock::now();
  ++stats_.frames;
  std::optional<cv::Mat> gray = decode(jpeg);
  if (!gray) return std::nullopt;
  const auto decoded = Clock::now();
  DetectionResult result = search(frame_id, capture_us, *gray);
  result.timings.decode_ms = elapsed_ms(start, decoded);
  result.timings.total_ms = elapsed_ms(start, Clock::now());
  return result;
}

DetectionResult FramePipeline::process_gray(uint32_t frame_id, int64_t capture_us, const cv::Mat& gray) {
  const auto start = Clock::now();
  ++stats_.frames;
  last_error_ = FrameError::none;
  DetectionResult result = search(frame_id, capture_us, gray);
  result.timings.total_ms = elapsed_ms(start, Clock::now());
  return result;
}

DetectionResult FramePipeline::search(uint32_t frame_id, int64_t capture_us, const cv::Mat& gray) {
  DetectionResult result;
  result.frame_id = frame_id;
  result.capture_us = capture_us;
  result.width_px = gray.cols;
  result.height_px = gray.rows;
  if (gray.size() != last_size_) {
    tracker_.reset();  // a resolution change invalidates every pixel position
    last_size_ = gray.size();
  }

  auto& timings = result.timings;
  const auto detect_start = Clock::now();
  std::vector<TagDetection>& tags = result.tags;

  std::optional<RoiPrediction> prediction;
  if (config_.use_roi) prediction = tracker_.predict(capture_us, gray.size());

  if (prediction) {
    // Small predicted tags at full resolution; large ones survive the cheaper configured decimation.
    const float decimate = prediction->max_size_px > config_.roi_decimate_above_px
                               ? std::max(config_.quad_decimate, config_.roi_decimate)
                               : config_.roi_decimate;
    tags = detector_.detect_region(gray, prediction->roi, decimate);
    ++timings.detector_calls;
    timings.used_roi = true;
    ++stats_.roi_frames;
    ++frames_since_full_;
    const bool missed = std::any_of(prediction->ids.begin(), prediction->ids.end(),
                                    [&](int id) { return !contains_id(tags, id); });
    // The periodic search looks for new tags outside the window; it adds to the ROI's detections
    // rather than replacing them, so that a far tag that only the full-resolution ROI sees is kept.
    const bool refresh_due =
        config_.full_search_every_frames > 0 && frames_since_full_ > config_.full_search_every_frames;
    if (missed || refresh_due) {
      merge(tags, detector_.detect(gray));
      ++timings.detector_calls;
      timings.used_full_fallback = missed;
      if (missed) ++stats_.full_fallbacks;
      ++stats_.full_searches;
      frames_since_full_ = 0;
    }
  } else {
    tags = detector_.detect(gray);
    ++timings.detector_calls;
    ++stats_.full_searches;
    frames_since_full_ = 0;
    const bool band_useful = config_.use_roi && config_.acquire_bands > 0 && config_.roi_decimate < config_.quad_decimate;
    if (tags.empty() && band_useful) {
      // Nothing at the decimated resolution: try one band at full resolution (far, small tags).
      const int bands = config_.acquire_bands;
      const int overlap = config_.acquire_band_overlap_px;
      const int band_height = (gray.rows + (bands - 1) * overlap + bands - 1) / bands;
      const int band = next_band_ % bands;
      next_band_ = (band + 1) % bands;
      const int y0 = std::max(0, band * (band_height - overlap));
      tags = detector_.detect_region(gray, cv::Rect(0, y0, gray.cols, band_height), config_.roi_decimate);
      ++timings.detector_calls;
      ++stats_.band_searches;
    }
  }

  if (tags.size() > config_.max_tags_per_frame) {
    std::partial_sort(tags.begin(), tags.begin() + static_cast<std::ptrdiff_t>(config_.max_tags_per_frame), tags.end(),
                      [](const TagDetection& a, const TagDetection& b) { return a.decision_margin > b.decision_margin; });
    stats_.tags_truncated += tags.size() - config_.max_tags_per_frame;
    tags.resize(config_.max_tags_per_frame);
  }
  std::sort(tags.begin(), tags.end(), [](const TagDetection& a, const TagDetection& b) { return a.id < b.id; });
  undistortion_.apply(tags);
  timings.detect_ms = elapsed_ms(detect_start, Clock::now());
  if (config_.use_roi) tracker_.update(capture_us, tags);
  return result;
}

}  // namespace fogbot::server::vision
