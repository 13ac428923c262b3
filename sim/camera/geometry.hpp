// Internal geometry of the camera renderer: convex polygons in the camera frame, clipped against the
// near plane, projected, clipped against a guard rectangle and filled with sub-pixel precision.
#pragma once

#include <array>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sim/camera/renderer.hpp"

namespace fogbot::sim::camera_internal {

/// A convex polygon of at most kMaxVertices vertices (a 16-sided cap clipped by five planes has at most 21).
template <typename Point>
struct SmallPolygon {
  static constexpr int kMaxVertices = 24;
  std::array<Point, kMaxVertices> points{};
  int count = 0;

  void push(const Point& point) {
    if (count < kMaxVertices) {
      points[static_cast<std::size_t>(count)] = point;
      ++count;
    }
  }
  const Point& operator[](int index) const { return points[static_cast<std::size_t>(index)]; }
  bool empty() const { return count < 3; }
};

using Polygon3 = SmallPolygon<Eigen::Vector3d>;
using Polygon2 = SmallPolygon<Eigen::Vector2d>;

/// The part of a polygon (camera frame) with z >= near_m (Sutherland-Hodgman against one plane).
Polygon3 clip_near(const Polygon3& polygon_camera, double near_m);

/// Projects every vertex; all vertices must have z > 0.
Polygon2 project_polygon(const CameraIntrinsics& intrinsics, const Polygon3& polygon_camera);

/// The part of a 2D polygon inside [x_min, x_max] x [y_min, y_max].
Polygon2 clip_rect(const Polygon2& polygon, double x_min, double y_min, double x_max, double y_max);

/// Clip near, project, clip to a guard band around the image. Empty when nothing is visible.
Polygon2 to_screen(const CameraIntrinsics& intrinsics, const Polygon3& polygon_camera, double near_m);

/// Fills a convex screen polygon (pixel-centre convention) with anti-aliased edges, 1/16 px precision.
void fill_convex(cv::Mat& image, const Polygon2& polygon, const cv::Scalar& colour);

/// The integer pixel rectangle covering the polygon, grown by margin_px and clipped to the image.
cv::Rect covering_rect(const Polygon2& polygon, cv::Size image_size, int margin_px);

}  // namespace fogbot::sim::camera_internal
