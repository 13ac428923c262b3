// Internal: paints the scene's objects (table, box with its tag, person) over the background: splits
// them into pieces, orders the pieces (paint_order.hpp) and draws each one's visible faces as filled
// convex polygons (surface_canvas.hpp), the tag as a perspective warp of its bounding box only
// (tag_warp.hpp).
#pragma once

#include <opencv2/core.hpp>

#include "sim/camera/board_warp.hpp"
#include "sim/camera/renderer.hpp"
#include "sim/camera/tag_texture.hpp"
#include "sim/camera/tag_warp.hpp"

namespace fogbot::sim::camera_internal {

/// Which scene objects were skipped for invalid geometry.
struct InvalidObjects {
  bool box = false;
  bool table = false;
  bool person = false;
  bool board = false;
};

/// The painter's textures and scratch buffers, reused between frames.
struct PaintResources {
  TagTextures tags;
  BoardTextures boards;
  WarpScratch scratch;
};

/// Paints the scene's objects over canvas, which holds the background (the board last, over
/// everything). Returns the rectangle covering every painted pixel (empty when nothing was painted).
cv::Rect paint_scene(const CameraConfig& config, double exposure_gain, const Pose3& world_from_camera,
                     const SceneView& scene, PaintResources& resources, cv::Mat& canvas, InvalidObjects& invalid);

}  // namespace fogbot::sim::camera_internal
