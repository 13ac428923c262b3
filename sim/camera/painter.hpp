// Internal: paints the scene's objects (table, box with its tag, person) over the background, in a
// painter's order, with visible faces as filled convex polygons and the tag as a perspective warp of
// its bounding box only.
#pragma once

#include <opencv2/core.hpp>

#include "sim/camera/renderer.hpp"
#include "sim/camera/tag_texture.hpp"

namespace fogbot::sim::camera_internal {

/// The tag on the box's -x face, in the box frame: its centre and the unit vectors of the tag
/// image's axes (right and down as seen upright from outside the face).
struct TagFrame {
  Eigen::Vector3d centre;
  Eigen::Vector3d right;
  Eigen::Vector3d down;
};
TagFrame tag_frame_in_box(const BoxView& box);

/// Buffers reused between frames by the tag warp.
struct TagScratch {
  cv::Mat scaled;
  cv::Mat colour;
  cv::Mat patch;
  cv::Mat mask;
};

/// Which scene objects were skipped for invalid geometry.
struct InvalidObjects {
  bool box = false;
  bool table = false;
  bool person = false;
};

/// Paints the scene's objects over canvas, which holds the background. Returns the rectangle covering
/// every painted pixel (empty when nothing was painted).
cv::Rect paint_scene(const CameraConfig& config, double exposure_gain, const Pose3& world_from_camera,
                     const SceneView& scene, TagTextures& tags, TagScratch& scratch, cv::Mat& canvas,
                     InvalidObjects& invalid);

}  // namespace fogbot::sim::camera_internal
