#include "sim/camera/tag_warp.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "sim/camera/background.hpp"
#include "sim/camera/geometry.hpp"

namespace fogbot::sim::camera_internal {
namespace {

constexpr double kPaperReflectance = 0.90;
constexpr double kInkReflectance = 0.05;

}  // namespace

TagFrame tag_frame_in_box(const BoxView& box) {
  return {Eigen::Vector3d(-0.5 * box.size_m.x(), 0.0, 0.0), Eigen::Vector3d(0.0, -1.0, 0.0),
          Eigen::Vector3d(0.0, 0.0, -1.0)};
}

void paint_tag(SurfaceCanvas& surfaces, TagTextures& tags, TagScratch& scratch, const BoxView& box) {
  const CameraConfig& config = surfaces.config;
  const CameraIntrinsics& k = config.intrinsics;
  const Pose3 camera_from_box = surfaces.camera_from_world * box.world_from_box;
  const TagFrame tag = tag_frame_in_box(box);
  const Eigen::Vector3d normal_world = box.world_from_box.rotation * Eigen::Vector3d(-1.0, 0.0, 0.0);
  if (!surfaces.faces_camera(box.world_from_box.transform(tag.centre), normal_world)) {
    return;
  }
  const Eigen::Vector3d centre_camera = camera_from_box.transform(tag.centre);
  const Eigen::Vector3d right_camera = camera_from_box.rotation * tag.right;
  const Eigen::Vector3d down_camera = camera_from_box.rotation * tag.down;
  const double cell_m = box.tag_size_m / kTagBlackCells;
  const double paper_half_cells = 0.5 * kTagTotalCells;

  // Pick the level from the projected size of a cell at the paper's corners.
  Polygon3 paper;
  const double corner_signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  auto paper_polygon = [&](double half_cells) {
    Polygon3 polygon;
    for (const auto& signs : corner_signs) {
      polygon.push(centre_camera + half_cells * cell_m * (signs[0] * right_camera + signs[1] * down_camera));
    }
    return polygon;
  };
  paper = paper_polygon(paper_half_cells);
  bool all_in_front = true;
  for (int i = 0; i < 4; ++i) {
    all_in_front = all_in_front && paper[i].z() > config.near_plane_m;
  }
  int level = kTagLevels - 1;
  if (all_in_front) {
    const Polygon2 projected = project_polygon(k, paper);
    double shortest_edge_px = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 4; ++i) {
      shortest_edge_px = std::min(shortest_edge_px, (projected[(i + 1) % 4] - projected[i]).norm());
    }
    const double cell_px = shortest_edge_px / kTagTotalCells;
    level = cell_px < 2.0 ? 0 : std::min(kTagLevels - 1, static_cast<int>(std::floor(std::log2(cell_px))));
  }
  const int texels_per_cell = 1 << level;
  const cv::Mat& bitmap = tags.pyramid(box.tag_id).levels[static_cast<std::size_t>(level)];

  // The padded texture covers one more texel each side; its screen footprint bounds the warp.
  const Polygon2 screen = to_screen(k, paper_polygon(paper_half_cells + 1.0 / texels_per_cell), config.near_plane_m);
  const cv::Rect roi = covering_rect(screen, surfaces.canvas.size(), 1);
  if (roi.area() == 0) {
    return;
  }

  // Radiance levels of ink and paper on this face.
  const double shade = lambert(normal_world) * surfaces.exposure_gain * kWhiteRadianceLevels;
  const double white = std::min(255.0, kPaperReflectance * shade);
  const double black = std::min(255.0, kInkReflectance * shade);
  cv::copyMakeBorder(bitmap, scratch.scaled, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar::all(255));
  scratch.scaled.convertTo(scratch.scaled, CV_8U, (white - black) / 255.0, black);
  const cv::Mat* texture = &scratch.scaled;
  if (config.color) {
    cv::cvtColor(scratch.scaled, scratch.colour, cv::COLOR_GRAY2BGR);
    texture = &scratch.colour;
  }

  // Texel (u, v) of the padded texture is centred at cell ((u - 1 + 0.5) / texels_per_cell) from the
  // paper's top-left corner; the plane point is centre + a right + b down with a, b in metres from the
  // tag centre. image ~ K [right down centre] (a, b, 1).
  const double texel_m = cell_m / texels_per_cell;
  const double offset_m = (0.5 - 1.0) * texel_m - paper_half_cells * cell_m;
  Eigen::Matrix3d plane_from_texture;
  plane_from_texture << texel_m, 0.0, offset_m,  //
      0.0, texel_m, offset_m,                     //
      0.0, 0.0, 1.0;
  Eigen::Matrix3d camera_matrix;
  camera_matrix << k.fx_px, 0.0, k.cx_px,  //
      0.0, k.fy_px, k.cy_px,               //
      0.0, 0.0, 1.0;
  Eigen::Matrix3d plane_basis;
  plane_basis.col(0) = right_camera;
  plane_basis.col(1) = down_camera;
  plane_basis.col(2) = centre_camera;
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
    // Every pixel's ray meets the paper in front of the camera, so the warp cannot fold.
    cv::warpPerspective(*texture, target, map, roi.size(), flags, cv::BORDER_TRANSPARENT);
  } else {
    // Part of the paper is behind the near plane: rays of some pixels in the box meet the paper's plane
    // behind the camera, so only the clipped polygon's pixels are copied.
    target.copyTo(scratch.patch);
    cv::warpPerspective(*texture, scratch.patch, map, roi.size(), flags, cv::BORDER_TRANSPARENT);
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
