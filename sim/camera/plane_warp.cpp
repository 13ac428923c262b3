#include "sim/camera/plane_warp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

namespace fogbot::sim::camera_internal {

int texture_level(const CameraConfig& config, const Polygon3& outline, int cells, int max_level) {
  for (int i = 0; i < outline.count; ++i) {
    if (!(outline[i].z() > config.near_plane_m)) return max_level;
  }
  const Polygon2 projected = project_polygon(config.intrinsics, outline);
  double shortest_edge_px = std::numeric_limits<double>::infinity();
  for (int i = 0; i < projected.count; ++i) {
    shortest_edge_px = std::min(shortest_edge_px, (projected[(i + 1) % projected.count] - projected[i]).norm());
  }
  const double cell_px = shortest_edge_px / cells;
  return cell_px < 2.0 ? 0 : std::min(max_level, static_cast<int>(std::floor(std::log2(cell_px))));
}

void warp_onto_plane(SurfaceCanvas& surfaces, WarpScratch& scratch, const cv::Mat& texture, double texel_m,
                     const Eigen::Vector2d& origin_m, const PlaneInCamera& plane, const Polygon3& footprint) {
  const CameraConfig& config = surfaces.config;
  const CameraIntrinsics& k = config.intrinsics;
  const Polygon2 screen = to_screen(k, footprint, config.near_plane_m);
  const cv::Rect roi = covering_rect(screen, surfaces.canvas.size(), 1);
  if (roi.area() == 0) {
    return;
  }
  bool all_in_front = true;
  for (int i = 0; i < footprint.count; ++i) {
    all_in_front = all_in_front && footprint[i].z() > config.near_plane_m;
  }
  const cv::Mat* source = &texture;
  if (config.color) {
    cv::cvtColor(texture, scratch.colour, cv::COLOR_GRAY2BGR);
    source = &scratch.colour;
  }
  // The plane point of texel (u, v) is centre + a right + b down with (a, b) = origin + texel (u + 0.5,
  // v + 0.5) - the half-texel of the pixel-centre convention; image ~ K [right down centre] (a, b, 1).
  Eigen::Matrix3d plane_from_texture;
  plane_from_texture << texel_m, 0.0, origin_m.x() + 0.5 * texel_m,  //
      0.0, texel_m, origin_m.y() + 0.5 * texel_m,                     //
      0.0, 0.0, 1.0;
  Eigen::Matrix3d camera_matrix;
  camera_matrix << k.fx_px, 0.0, k.cx_px,  //
      0.0, k.fy_px, k.cy_px,               //
      0.0, 0.0, 1.0;
  Eigen::Matrix3d plane_basis;
  plane_basis.col(0) = plane.right;
  plane_basis.col(1) = plane.down;
  plane_basis.col(2) = plane.centre;
  const Eigen::Matrix3d image_from_texture = camera_matrix * plane_basis * plane_from_texture;
  Eigen::Matrix3d roi_to_image = Eigen::Matrix3d::Identity();
  roi_to_image(0, 2) = roi.x;
  roi_to_image(1, 2) = roi.y;
  const Eigen::Matrix3d texture_from_roi = image_from_texture.inverse() * roi_to_image;
  cv::Mat map(3, 3, CV_64F);
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      map.at<double>(r, c) = texture_from_roi(r, c);
    }
  }
  const int flags = cv::INTER_LINEAR | cv::WARP_INVERSE_MAP;
  cv::Mat target = surfaces.canvas(roi);
  if (all_in_front) {
    // Every pixel's ray meets the plane in front of the camera, so the warp cannot fold.
    cv::warpPerspective(*source, target, map, roi.size(), flags, cv::BORDER_TRANSPARENT);
  } else {
    // Part of it is behind the near plane: rays of some pixels in the box meet the plane behind the
    // camera, so only the clipped polygon's pixels are copied.
    target.copyTo(scratch.patch);
    cv::warpPerspective(*source, scratch.patch, map, roi.size(), flags, cv::BORDER_TRANSPARENT);
    scratch.mask.create(roi.size(), CV_8UC1);
    scratch.mask.setTo(0);
    std::array<cv::Point, Polygon2::kMaxVertices> points{};
    for (int i = 0; i < screen.count; ++i) {
      points[static_cast<std::size_t>(i)] = cv::Point(static_cast<int>(std::lround((screen[i].x() - roi.x) * 16.0)),
                                                      static_cast<int>(std::lround((screen[i].y() - roi.y) * 16.0)));
    }
    cv::fillConvexPoly(scratch.mask, points.data(), screen.count, cv::Scalar(255), cv::LINE_8, 4);
    scratch.patch.copyTo(target, scratch.mask);
  }
  surfaces.dirty |= roi;
}

}  // namespace fogbot::sim::camera_internal
