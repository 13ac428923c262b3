#include "sim/camera/geometry.hpp"

#include <algorithm>
#include <cmath>

#include <opencv2/imgproc.hpp>

namespace fogbot::sim::camera_internal {
namespace {

// Sutherland-Hodgman against one half plane, given the signed distance of a vertex (>= 0 inside).
template <typename Point, typename Distance>
SmallPolygon<Point> clip_half(const SmallPolygon<Point>& polygon, Distance distance) {
  SmallPolygon<Point> result;
  if (polygon.count == 0) {
    return result;
  }
  for (int i = 0; i < polygon.count; ++i) {
    const Point& current = polygon[i];
    const Point& next = polygon[(i + 1) % polygon.count];
    const double d_current = distance(current);
    const double d_next = distance(next);
    if (d_current >= 0.0) {
      result.push(current);
    }
    // Strict crossings only: a vertex on the boundary is kept once, as an inside vertex.
    if ((d_current > 0.0 && d_next < 0.0) || (d_current < 0.0 && d_next > 0.0)) {
      const double t = d_current / (d_current - d_next);
      result.push(current + t * (next - current));
    }
  }
  return result;
}

}  // namespace

Polygon3 clip_near(const Polygon3& polygon_camera, double near_m) {
  return clip_half(polygon_camera, [near_m](const Eigen::Vector3d& p) { return p.z() - near_m; });
}

Polygon2 project_polygon(const CameraIntrinsics& intrinsics, const Polygon3& polygon_camera) {
  Polygon2 result;
  for (int i = 0; i < polygon_camera.count; ++i) {
    result.push(project(intrinsics, polygon_camera[i]));
  }
  return result;
}

Polygon2 clip_rect(const Polygon2& polygon, double x_min, double y_min, double x_max, double y_max) {
  Polygon2 result = clip_half(polygon, [x_min](const Eigen::Vector2d& p) { return p.x() - x_min; });
  result = clip_half(result, [x_max](const Eigen::Vector2d& p) { return x_max - p.x(); });
  result = clip_half(result, [y_min](const Eigen::Vector2d& p) { return p.y() - y_min; });
  return clip_half(result, [y_max](const Eigen::Vector2d& p) { return y_max - p.y(); });
}

Polygon2 to_screen(const CameraIntrinsics& intrinsics, const Polygon3& polygon_camera, double near_m) {
  const Polygon3 clipped = clip_near(polygon_camera, near_m);
  if (clipped.empty()) {
    return {};
  }
  // The guard band keeps fixed-point coordinates small; its edges are outside the image, so they
  // never show.
  const double guard_px = 8.0;
  Polygon2 screen = clip_rect(project_polygon(intrinsics, clipped), -guard_px, -guard_px,
                              intrinsics.width_px - 1.0 + guard_px, intrinsics.height_px - 1.0 + guard_px);
  if (screen.empty()) {
    return {};
  }
  return screen;
}

void fill_convex(cv::Mat& image, const Polygon2& polygon, const cv::Scalar& colour) {
  if (polygon.empty()) {
    return;
  }
  constexpr int kShiftBits = 4;
  constexpr double kScale = 1 << kShiftBits;
  std::array<cv::Point, Polygon2::kMaxVertices> points{};
  for (int i = 0; i < polygon.count; ++i) {
    points[static_cast<std::size_t>(i)] = cv::Point(static_cast<int>(std::lround(polygon[i].x() * kScale)),
                                                    static_cast<int>(std::lround(polygon[i].y() * kScale)));
  }
  cv::fillConvexPoly(image, points.data(), polygon.count, colour, cv::LINE_AA, kShiftBits);
}

cv::Rect covering_rect(const Polygon2& polygon, cv::Size image_size, int margin_px) {
  if (polygon.empty()) {
    return {};
  }
  double x_min = polygon[0].x();
  double x_max = x_min;
  double y_min = polygon[0].y();
  double y_max = y_min;
  for (int i = 1; i < polygon.count; ++i) {
    x_min = std::min(x_min, polygon[i].x());
    x_max = std::max(x_max, polygon[i].x());
    y_min = std::min(y_min, polygon[i].y());
    y_max = std::max(y_max, polygon[i].y());
  }
  const int left = static_cast<int>(std::floor(x_min)) - margin_px;
  const int top = static_cast<int>(std::floor(y_min)) - margin_px;
  const int right = static_cast<int>(std::ceil(x_max)) + margin_px + 1;
  const int bottom = static_cast<int>(std::ceil(y_max)) + margin_px + 1;
  const cv::Rect rect(cv::Point(left, top), cv::Point(right, bottom));
  return rect & cv::Rect(0, 0, image_size.width, image_size.height);
}

}  // namespace fogbot::sim::camera_internal
