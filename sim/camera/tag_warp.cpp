#include "sim/camera/tag_warp.hpp"

#include <algorithm>
#include <cmath>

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
  const double corner_signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
  auto paper_polygon = [&](double half_cells) {
    Polygon3 polygon;
    for (const auto& signs : corner_signs) {
      polygon.push(centre_camera + half_cells * cell_m * (signs[0] * right_camera + signs[1] * down_camera));
    }
    return polygon;
  };
  // The level whose texels are one to two pixels wide at the paper's nearest corner.
  const int level = texture_level(config, paper_polygon(paper_half_cells), kTagTotalCells, kTagLevels - 1);
  const int texels_per_cell = 1 << level;
  const cv::Mat& bitmap = tags.pyramid(box.tag_id).levels[static_cast<std::size_t>(level)];

  // Radiance levels of ink and paper on this face; the texture is padded with one texel of white.
  const double shade = lambert(normal_world) * surfaces.exposure_gain * kWhiteRadianceLevels;
  const double white = std::min(255.0, kPaperReflectance * shade);
  const double black = std::min(255.0, kInkReflectance * shade);
  cv::copyMakeBorder(bitmap, scratch.scaled, 1, 1, 1, 1, cv::BORDER_CONSTANT, cv::Scalar::all(255));
  scratch.scaled.convertTo(scratch.scaled, CV_8U, (white - black) / 255.0, black);
  const double texel_m = cell_m / texels_per_cell;
  const double origin_m = -texel_m - paper_half_cells * cell_m;
  warp_onto_plane(surfaces, scratch, scratch.scaled, texel_m, Eigen::Vector2d(origin_m, origin_m),
                  PlaneInCamera{centre_camera, right_camera, down_camera},
                  paper_polygon(paper_half_cells + 1.0 / texels_per_cell));
}

}  // namespace fogbot::sim::camera_internal
