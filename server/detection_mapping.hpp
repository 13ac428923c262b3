#pragma once
// What one camera frame's detection means to the rest of the server: the cloud controller's input
// (the target tag, or its absence, at the frame's capture time on the server's clock) and what the
// operators are shown. Pure.
#include <cstdint>

#include "protocol/clock_sync.hpp"
#include "protocol/messages.hpp"
#include "server/ibvs/geometry.hpp"
#include "server/vision/detection_types.hpp"

namespace fogbot::server {

/// The detected tag with target_tag_id, or !visible when there is none. When target_tag_id is
/// negative (the pickup follows no tag yet) the largest tag in view, by its undistorted size: the
/// nearest one for tags of one printed size, which the controller then locks on and follows alone
/// (docs/ibvs.md, "Which tag"); the first of equal sizes. Its centre and size in undistorted pixels
/// (TagDetection::undistorted), which the controller's pinhole model takes; the size is its vertical
/// edges' mean (ibvs::size_from_corners), which does not shrink off the tag's normal. The capture time is brought to the server's clock through robot_clock when it is synced;
/// otherwise it is now_us (the controller is not fed unsynced frames, but operators and the trace
/// still see them). Its angle off the tag's normal from the undistorted corners in `camera`, the
/// controller's model (ibvs::off_normal_from_corners with min_edge_difference).
ibvs::Features target_features(const vision::DetectionResult& result, int target_tag_id,
                               const protocol::ClockSync& robot_clock, std::int64_t now_us,
                               const ibvs::CameraModel& camera, double min_edge_difference);

/// The operators' view of a detection: every tag up to protocol::kMaxTagsPerFrame, in the result's
/// order, capture time on the robot's clock as the robot stamped it.
protocol::Detections operator_detections(const vision::DetectionResult& result);

}  // namespace fogbot::server
