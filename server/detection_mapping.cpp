#include "server/detection_mapping.hpp"

#include <algorithm>

namespace fogbot::server {

ibvs::Features target_features(const vision::DetectionResult& result, int target_tag_id,
                               const protocol::ClockSync& robot_clock, std::int64_t now_us,
                               const ibvs::CameraModel& camera, double min_edge_difference) {
  ibvs::Features f;
  f.capture_us = robot_clock.valid() ? robot_clock.to_local(result.capture_us) : now_us;
  const vision::TagDetection* chosen = nullptr;
  for (const auto& tag : result.tags) {
    if (target_tag_id >= 0) {
      if (tag.id != target_tag_id) continue;
      chosen = &tag;
      break;
    }
    if (chosen == nullptr || tag.undistorted.size_px > chosen->undistorted.size_px) chosen = &tag;
  }
  if (chosen == nullptr) return f;
  f.visible = true;
  f.tag_id = chosen->id;
  // The controller's pinhole model: the geometry in undistorted pixels.
  f.centre_x_px = chosen->undistorted.centre_px.x;
  f.centre_y_px = chosen->undistorted.centre_px.y;
  std::array<Eigen::Vector2d, 4> corners;
  for (std::size_t k = 0; k < 4; ++k) corners[k] = {chosen->undistorted.corners_px[k].x, chosen->undistorted.corners_px[k].y};
  // The depth feature from the vertical edges, which the robot's heading off the normal does not
  // shrink (ibvs::size_from_corners); the four edges' mean if the corners are degenerate.
  const double vertical_px = ibvs::size_from_corners(corners);
  f.size_px = vertical_px > 0 ? vertical_px : chosen->undistorted.size_px;
  f.off_normal_rad = ibvs::off_normal_from_corners(corners, camera, min_edge_difference);
  return f;
}

protocol::Detections operator_detections(const vision::DetectionResult& result) {
  protocol::Detections d;
  d.frame_id = result.frame_id;
  d.capture_time_us = result.capture_us;
  d.width_px = static_cast<std::uint16_t>(result.width_px);
  d.height_px = static_cast<std::uint16_t>(result.height_px);
  d.detect_ms = static_cast<float>(result.timings.total_ms);
  d.count = static_cast<std::uint8_t>(std::min(result.tags.size(), protocol::kMaxTagsPerFrame));
  for (std::size_t i = 0; i < d.count; ++i) {
    const auto& tag = result.tags[i];
    auto& o = d.tags[i];
    o.id = tag.id;
    for (std::size_t k = 0; k < 4; ++k) {
      o.corners_px[2 * k] = tag.corners_px[k].x;
      o.corners_px[2 * k + 1] = tag.corners_px[k].y;
    }
    o.centre_x_px = tag.centre_px.x;
    o.centre_y_px = tag.centre_px.y;
    o.size_px = tag.size_px;
    o.decision_margin = tag.decision_margin;
  }
  return d;
}

}  // namespace fogbot::server
