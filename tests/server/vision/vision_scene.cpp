#include "tests/server/vision/vision_scene.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgcodecs.hpp>

namespace fogbot::server::vision::testing {

namespace {

constexpr double kCameraHeightM = 0.5;

sim::CameraConfig camera_config(double noise_sigma, uint64_t seed, double blur_px) {
  sim::CameraConfig config;  // 640x480, f = 600 px, principal point (319.5, 239.5)
  config.noise_sigma = noise_sigma;
  config.seed = seed;
  config.blur_px = blur_px;
  return config;
}

cv::Point2f to_cv(const Eigen::Vector2d& p) { return {static_cast<float>(p.x()), static_cast<float>(p.y())}; }

}  // namespace

Scene::Scene(double noise_sigma, uint64_t seed, double blur_px)
    : renderer_(camera_config(noise_sigma, seed, blur_px)) {}

Scene::Scene(const sim::CameraConfig& config) : renderer_(config) {}

sim::Pose3 Scene::camera_pose() const {
  sim::Pose3 pose;
  pose.rotation = sim::forward_left_up_from_optical();
  pose.translation_m = Eigen::Vector3d(0.0, 0.0, kCameraHeightM);
  return pose;
}

RenderedTag Scene::render(const TagPlacement& placement) {
  sim::BoxView box;
  box.tag_id = placement.tag_id;
  box.tag_size_m = placement.tag_size_m;
  box.size_m = Eigen::Vector3d(0.30, 0.30, 0.30);
  // The tag is centred on the box's -x face; place that face centre at the wanted point, the box
  // turned by yaw about the vertical so that the view makes yaw_deg with the tag normal.
  const double yaw_rad = placement.yaw_deg * std::numbers::pi / 180.0;
  box.world_from_box.rotation = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Vector3d tag_centre_world(placement.distance_m, placement.lateral_m, kCameraHeightM + placement.vertical_m);
  const Eigen::Vector3d tag_centre_box(-box.size_m.x() / 2.0, 0.0, 0.0);
  box.world_from_box.translation_m = tag_centre_world - box.world_from_box.rotation * tag_centre_box;

  sim::SceneView scene;
  scene.box = box;
  RenderedTag out;
  const sim::Pose3 camera = camera_pose();
  out.gray = renderer_.render(camera, scene);
  const sim::TagCorners truth = renderer_.project_tag(camera, box);
  out.visible = truth.in_image;
  for (std::size_t k = 0; k < 4; ++k) out.truth_px[k] = to_cv(truth.corners_px[k]);
  out.truth_centre_px = to_cv(truth.centre_px);
  return out;
}

cv::Mat Scene::render_empty() { return renderer_.render(camera_pose(), sim::SceneView{}); }

std::vector<uint8_t> encode_jpeg(const cv::Mat& gray, int quality) {
  std::vector<uint8_t> bytes;
  cv::imencode(".jpg", gray, bytes, {cv::IMWRITE_JPEG_QUALITY, quality});
  return bytes;
}

double median_corner_error_px(const std::array<cv::Point2f, 4>& detected, const std::array<cv::Point2f, 4>& truth) {
  std::array<double, 4> errors{};
  for (std::size_t k = 0; k < 4; ++k) errors[k] = std::hypot(detected[k].x - truth[k].x, detected[k].y - truth[k].y);
  std::sort(errors.begin(), errors.end());
  return 0.5 * (errors[1] + errors[2]);
}

std::vector<TagPlacement> approach_sequence(int frames, double start_m, double end_m, double sway_m,
                                            double max_yaw_deg) {
  std::vector<TagPlacement> sequence;
  sequence.reserve(static_cast<std::size_t>(std::max(frames, 0)));
  for (int i = 0; i < frames; ++i) {
    const double s = frames > 1 ? static_cast<double>(i) / (frames - 1) : 0.0;
    TagPlacement p;
    // Geometric spacing: equal relative steps, so that the tag grows by the same factor each frame.
    p.distance_m = start_m * std::pow(end_m / start_m, s);
    // Sway shrinks with distance so that the tag stays in view at 0.5 m.
    p.lateral_m = sway_m * std::sin(2.0 * std::numbers::pi * 1.5 * s) * std::min(1.0, p.distance_m / 2.0);
    p.vertical_m = 0.05 * std::sin(2.0 * std::numbers::pi * 2.0 * s) * std::min(1.0, p.distance_m / 2.0);
    p.yaw_deg = max_yaw_deg * std::sin(2.0 * std::numbers::pi * s);
    sequence.push_back(p);
  }
  return sequence;
}

}  // namespace fogbot::server::vision::testing
