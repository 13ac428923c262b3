#pragma once
// Detections made by hand, for the tests of the tracker and of what the server does with results:
// square upright tags in libapriltag's corner order.
#include <initializer_list>

#include "server/vision/detection_types.hpp"

namespace fogbot::server::vision::testing {

inline TagDetection square_tag(int id, float cx, float cy, float size_px, float margin = 50.0f) {
  TagDetection tag;
  tag.id = id;
  const float h = size_px / 2;
  tag.corners_px = {cv::Point2f(cx - h, cy + h), cv::Point2f(cx + h, cy + h), cv::Point2f(cx + h, cy - h),
                    cv::Point2f(cx - h, cy - h)};
  tag.centre_px = {cx, cy};
  tag.size_px = size_px;
  tag.decision_margin = margin;
  tag.undistorted = UndistortedTag{tag.corners_px, tag.centre_px, tag.size_px};  // a pinhole camera's
  return tag;
}

inline DetectionResult detection(std::uint32_t frame_id, std::int64_t capture_us,
                                         std::initializer_list<TagDetection> tags) {
  DetectionResult r;
  r.frame_id = frame_id;
  r.capture_us = capture_us;
  r.width_px = 640;
  r.height_px = 480;
  r.tags = tags;
  r.timings.total_ms = 12.5;
  return r;
}

}  // namespace fogbot::server::vision::testing
