#pragma once
// Tag corners from the distorted camera image to the undistorted (pinhole) image of the same
// intrinsics, with OpenCV's cv::undistortPoints (iterated to convergence, not its 5-step default),
// so that the IBVS controller, which knows only the pinhole model, sees the geometry it assumes:
// the centre where the tag's diagonals cross and the size as the mean edge, both in undistorted
// pixels. The corners themselves stay in the image's pixels for the tracker and the operators' view.
#include <vector>

#include "common/camera_model.hpp"
#include "server/vision/detection_types.hpp"

namespace fogbot::server::vision {

/// Fills TagDetection::undistorted for a camera model (a copy of the raw geometry without distortion).
class CornerUndistortion {
 public:
  /// The simulator's pinhole camera: the undistorted geometry is the raw one.
  CornerUndistortion() = default;
  /// Validates the model (std::invalid_argument naming the field).
  explicit CornerUndistortion(const camera::CameraModel& model);

  /// Sets every tag's `undistorted` from its corners.
  void apply(std::vector<TagDetection>& tags) const;
  [[nodiscard]] const camera::CameraModel& model() const { return model_; }

 private:
  camera::CameraModel model_;
};

/// The undistorted geometry of four corners already in pinhole pixels: the corners, the crossing of
/// the diagonals (0-2 and 1-3; their mean if parallel) and the mean edge length.
UndistortedTag pinhole_geometry(const std::array<cv::Point2f, 4>& corners_px);

}  // namespace fogbot::server::vision
