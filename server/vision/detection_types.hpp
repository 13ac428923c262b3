#pragma once
// Value types produced by the vision pipeline. Pixel coordinates follow OpenCV's convention: the
// centre of pixel (0, 0) is at (0, 0). libapriltag reports centres at +0.5; TagDetector removes that.
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

namespace fogbot::server::vision {

/// A tag's geometry in the undistorted (pinhole) image of the robot's camera: what the IBVS
/// controller takes (CornerUndistortion). For a camera without distortion, the raw geometry.
struct UndistortedTag {
  std::array<cv::Point2f, 4> corners_px{};
  cv::Point2f centre_px{};  // where the diagonals cross
  float size_px = 0;        // mean length of the four edges
};

/// One decoded tag in full-frame coordinates.
struct TagDetection {
  int id = -1;
  /// libapriltag's order, counter-clockwise around the tag as seen in the image (y down): for an
  /// upright tag, bottom-left, bottom-right, top-right, top-left.
  std::array<cv::Point2f, 4> corners_px{};
  cv::Point2f centre_px{};  // the homography's image of the tag centre
  float size_px = 0;        // mean length of the four edges
  float decision_margin = 0;
  int hamming = 0;
  UndistortedTag undistorted;  // filled by FramePipeline from its camera model
};

/// Wall time spent on one frame, measured with std::chrono::steady_clock.
struct FrameTimings {
  double decode_ms = 0;
  double detect_ms = 0;  // every detector call of this frame (ROI, fallback, acquisition band)
  double total_ms = 0;   // decode + detect + bookkeeping, excluding the queue wait
  double queue_ms = 0;   // submit() to start of processing; 0 when called synchronously
  bool used_roi = false;            // the frame was searched through the tracker's ROI first
  bool used_full_fallback = false;  // the ROI search missed a tracked tag, so the full frame was searched
  int detector_calls = 0;
};

/// Everything the pipeline says about one frame.
struct DetectionResult {
  uint32_t frame_id = 0;
  int64_t capture_us = 0;  // the robot's capture time, passed through
  int width_px = 0;
  int height_px = 0;
  std::vector<TagDetection> tags;
  FrameTimings timings;
};

}  // namespace fogbot::server::vision
