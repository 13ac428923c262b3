// Internal: a flat printed texture (the tag's paper, a chessboard) drawn onto its plane in the camera
// frame with a bilinear perspective warp of its screen footprint's bounding box only (a full-frame
// warp costs several times more), folding-safe when part of it is behind the near plane.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sim/camera/geometry.hpp"
#include "sim/camera/surface_canvas.hpp"

namespace fogbot::sim::camera_internal {

/// Buffers reused between frames by the warps.
struct WarpScratch {
  cv::Mat scaled;
  cv::Mat colour;
  cv::Mat patch;
  cv::Mat mask;
};

/// A plane in the camera frame: a point on it and its unit axes (the texture's right and down).
struct PlaneInCamera {
  Eigen::Vector3d centre;
  Eigen::Vector3d right;
  Eigen::Vector3d down;
};

/// The pyramid level (log2 texels per cell) whose texels cover one to two pixels across the
/// shortest projected edge of `outline` (a polygon of `cells` cells across), at most max_level.
/// max_level when a corner is not in front of the near plane.
int texture_level(const CameraConfig& config, const Polygon3& outline, int cells, int max_level);

/// Warps `texture` (grey 0..255, already shaded to the frame's levels; converted to BGR for a colour
/// frame) onto `plane`. Texel (i, j) is centred at plane coordinates origin_m + texel_m (i + 0.5,
/// j + 0.5) along (right, down). `footprint` (camera frame) bounds the texture on the plane.
void warp_onto_plane(SurfaceCanvas& surfaces, WarpScratch& scratch, const cv::Mat& texture, double texel_m,
                     const Eigen::Vector2d& origin_m, const PlaneInCamera& plane, const Polygon3& footprint);

}  // namespace fogbot::sim::camera_internal
