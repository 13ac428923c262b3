#include "sim/camera/renderer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "sim/camera/background.hpp"
#include "sim/camera/lens_effects.hpp"
#include "sim/camera/painter.hpp"

namespace fogbot::sim {
namespace ci = camera_internal;

namespace {

constexpr int kNoisePaddingPx = 64;

[[noreturn]] void reject(const std::string& message) { throw std::invalid_argument("CameraConfig: " + message); }

bool finite_positive(double value) { return std::isfinite(value) && value > 0.0; }

void validate_config(const CameraConfig& config) {
  config.intrinsics.validate();
  if (const char* why = config.realism.problem()) reject(std::string("realism.") + why);
  if (!std::isfinite(config.noise_sigma) || config.noise_sigma < 0.0 || config.noise_sigma > 50.0) {
    reject("noise_sigma must be in [0, 50] grey levels");
  }
  if (!std::isfinite(config.blur_px) || config.blur_px < 0.0 || config.blur_px > 10.0) {
    reject("blur_px must be in [0, 10] pixels");
  }
  if (!finite_positive(config.exposure_gain) || config.exposure_gain > 8.0) {
    reject("exposure_gain must be in (0, 8]");
  }
  if (!finite_positive(config.near_plane_m) || config.near_plane_m > 1.0) {
    reject("near_plane_m must be in (0, 1] metres");
  }
  if (!finite_positive(config.background_camera_height_m) || config.background_camera_height_m > 10.0) {
    reject("background_camera_height_m must be in (0, 10] metres");
  }
  if (!std::isfinite(config.background_wall_distance_m) || config.background_wall_distance_m <= 0.5 ||
      config.background_wall_distance_m > 100.0) {
    reject("background_wall_distance_m must be in (0.5, 100] metres");
  }
}

}  // namespace

Eigen::Matrix3d forward_left_up_from_optical() {
  Eigen::Matrix3d rotation;
  // Columns: the optical x (right), y (down) and z (forward) axes in the body frame.
  rotation << 0.0, 0.0, 1.0,  //
      -1.0, 0.0, 0.0,         //
      0.0, -1.0, 0.0;
  return rotation;
}

Eigen::Vector2d project(const CameraIntrinsics& intrinsics, const Eigen::Vector3d& point_camera) {
  if (!(point_camera.z() > 0.0)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  return {intrinsics.fx_px * point_camera.x() / point_camera.z() + intrinsics.cx_px,
          intrinsics.fy_px * point_camera.y() / point_camera.z() + intrinsics.cy_px};
}

bool write_png(const cv::Mat& image, const std::string& path) {
  if (image.empty() || (image.type() != CV_8UC1 && image.type() != CV_8UC3) || path.empty()) {
    return false;
  }
  try {
    return cv::imwrite(path, image);
  } catch (const cv::Exception&) {
    return false;
  }
}


struct CameraRenderer::Impl {
  explicit Impl(const CameraConfig& config)
      : lens(ci::make_lens_map(config.intrinsics)),
        ideal_config(ideal_of(config, lens)),
        background(ci::background_maps(ideal_config)),
        shading(ci::make_shading(config.intrinsics, config.realism, config.seed, config.color)),
        exposure(config.realism, config.seed),
        rng(config.seed) {
    if (config.noise_sigma <= 0.0) {
      return;
    }
    // The noise texture is one frame plus a margin; each frame adds it at a random offset, which
    // costs two saturating 8-bit passes instead of a random draw per pixel. Signed Gaussian noise is
    // kept as two parts: pixel = sat(sat(pixel + positive) - negative).
    const int type = config.color ? CV_8UC3 : CV_8UC1;
    const int rows = config.intrinsics.height_px + kNoisePaddingPx;
    const int cols = config.intrinsics.width_px + kNoisePaddingPx;
    noise_positive.create(rows, cols, type);
    noise_negative.create(rows, cols, type);
    std::mt19937_64 noise_rng(config.seed ^ 0x6A09E667F3BCC909ULL);
    std::normal_distribution<double> normal(0.0, config.noise_sigma);
    const int channels = config.color ? 3 : 1;
    for (int r = 0; r < rows; ++r) {
      auto* positive = noise_positive.ptr<uint8_t>(r);
      auto* negative = noise_negative.ptr<uint8_t>(r);
      for (int c = 0; c < cols * channels; ++c) {
        const double clipped = std::clamp(std::round(normal(noise_rng)), -127.0, 127.0);
        positive[c] = static_cast<uint8_t>(clipped > 0.0 ? clipped : 0.0);
        negative[c] = static_cast<uint8_t>(clipped < 0.0 ? -clipped : 0.0);
      }
    }
  }

  // The configuration the painter draws with: the ideal pinhole image (grown when the lens pulls
  // pixels in from outside it).
  static CameraConfig ideal_of(CameraConfig config, const ci::LensMap& lens) {
    config.intrinsics = lens.ideal;
    return config;
  }

  ci::LensMap lens;
  CameraConfig ideal_config;
  std::shared_ptr<const ci::BackgroundMaps> background;
  cv::Mat shading;
  ci::ExposureState exposure;
  ci::MotionBlur motion_blur;
  CameraMotion motion;
  cv::Mat noise_positive;
  cv::Mat noise_negative;
  std::mt19937_64 rng;
  ci::PaintResources paint;
  // Scratch buffers, reused between frames.
  cv::Mat ideal;
  cv::Mat canvas;
  cv::Mat blurred;
};

CameraRenderer::CameraRenderer(const CameraConfig& config) : config_(config) {
  validate_config(config_);
  impl_ = std::make_unique<Impl>(config_);
}

CameraRenderer::~CameraRenderer() = default;
CameraRenderer::CameraRenderer(CameraRenderer&&) noexcept = default;
CameraRenderer& CameraRenderer::operator=(CameraRenderer&&) noexcept = default;

void CameraRenderer::set_exposure_gain(double exposure_gain) {
  if (!finite_positive(exposure_gain) || exposure_gain > 8.0) {
    throw std::invalid_argument("CameraRenderer::set_exposure_gain: gain must be in (0, 8]");
  }
  config_.exposure_gain = exposure_gain;
}

void CameraRenderer::set_camera_motion(const CameraMotion& motion) {
  impl_->motion = motion.linear_mps.allFinite() && motion.angular_radps.allFinite() ? motion : CameraMotion{};
}

TagCorners CameraRenderer::project_tag(const Pose3& world_from_camera, const BoxView& box) const {
  TagCorners result;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  result.corners_px.fill(Eigen::Vector2d(nan, nan));
  result.distorted_px.fill(Eigen::Vector2d(nan, nan));
  result.centre_px = Eigen::Vector2d(nan, nan);
  const Pose3 camera_from_box = world_from_camera.inverse() * box.world_from_box;
  const ci::TagFrame tag = ci::tag_frame_in_box(box);
  const double half = 0.5 * box.tag_size_m;
  // libapriltag's p[0..3] order: bottom-left, bottom-right, top-right, top-left of the upright tag.
  const double right_signs[4] = {-1, 1, 1, -1};
  const double down_signs[4] = {1, 1, -1, -1};
  bool in_front = true;
  std::array<Eigen::Vector3d, 4> corners_camera;
  for (std::size_t i = 0; i < 4; ++i) {
    corners_camera[i] =
        camera_from_box.transform(tag.centre + half * (right_signs[i] * tag.right + down_signs[i] * tag.down));
    in_front = in_front && corners_camera[i].z() > config_.near_plane_m;
  }
  if (!in_front) {
    return result;
  }
  result.in_front = true;
  result.in_image = true;
  const CameraIntrinsics& k = config_.intrinsics;
  for (std::size_t i = 0; i < 4; ++i) {
    result.corners_px[i] = project(k, corners_camera[i]);
    const camera::Point2 d = camera::distort_pixel(k, {result.corners_px[i].x(), result.corners_px[i].y()});
    result.distorted_px[i] = Eigen::Vector2d(d.x, d.y);
    const Eigen::Vector2d& p = result.distorted_px[i];
    result.in_image = result.in_image && p.x() >= -0.5 && p.x() <= k.width_px - 0.5 && p.y() >= -0.5 &&
                      p.y() <= k.height_px - 0.5;
  }
  result.centre_px = project(k, camera_from_box.transform(tag.centre));
  return result;
}

std::vector<Eigen::Vector2d> CameraRenderer::project_board(const Pose3& world_from_camera,
                                                           const BoardView& board) const {
  std::vector<Eigen::Vector2d> out;
  if (!ci::valid_board(board)) return out;
  const Pose3 camera_from_board = world_from_camera.inverse() * board.world_from_board;
  for (const Eigen::Vector3d& corner : ci::board_inner_corners(board)) {
    const Eigen::Vector3d p = camera_from_board.transform(corner);
    if (!(p.z() > config_.near_plane_m)) return {};
    const Eigen::Vector2d pinhole = project(config_.intrinsics, p);
    const camera::Point2 d = camera::distort_pixel(config_.intrinsics, {pinhole.x(), pinhole.y()});
    out.emplace_back(d.x, d.y);
  }
  return out;
}

cv::Mat CameraRenderer::render(const Pose3& world_from_camera, const SceneView& scene) {
  cv::Mat image;
  render_into(image, world_from_camera, scene);
  return image;
}

CameraFrame CameraRenderer::capture(int64_t now_us, const Pose3& world_from_camera, const SceneView& scene) {
  CameraFrame frame;
  frame.sequence = counters_.frames;
  frame.capture_time_us = now_us;
  render_into(frame.image, world_from_camera, scene);
  return frame;
}

void CameraRenderer::render_into(cv::Mat& image, const Pose3& world_from_camera, const SceneView& scene) {
  const CameraIntrinsics& k = config_.intrinsics;
  const int type = config_.color ? CV_8UC3 : CV_8UC1;
  image.create(k.height_px, k.width_px, type);
  ++counters_.frames;
  if (!world_from_camera.rotation.allFinite() || !world_from_camera.translation_m.allFinite()) {
    ++counters_.invalid_camera_poses;
    image.setTo(cv::Scalar::all(0));
    return;
  }
  Impl& impl = *impl_;
  // With distortion the scene is painted into the ideal (pinhole) image and remapped through the lens.
  const bool lens = !impl.lens.map_xy.empty();
  const CameraIntrinsics& ideal_k = impl.ideal_config.intrinsics;
  cv::Mat& target = lens ? impl.ideal : image;
  target.create(ideal_k.height_px, ideal_k.width_px, type);

  const bool blur = config_.blur_px > 0.0;
  const double gain = config_.exposure_gain * impl.exposure.gain();
  if (blur) {
    // Objects are drawn over the sharp background, then blurred and pasted over the pre-blurred one.
    impl.canvas.create(ideal_k.height_px, ideal_k.width_px, type);
    ci::draw_background(*impl.background, ideal_k, world_from_camera, gain, false, impl.canvas);
    ci::draw_background(*impl.background, ideal_k, world_from_camera, gain, true, target);
  } else {
    ci::draw_background(*impl.background, ideal_k, world_from_camera, gain, false, target);
  }
  cv::Mat& canvas = blur ? impl.canvas : target;
  ci::InvalidObjects invalid;
  const cv::Rect dirty = ci::paint_scene(impl.ideal_config, gain, world_from_camera, scene, impl.paint, canvas, invalid);
  counters_.invalid_boxes += invalid.box ? 1U : 0U;
  counters_.invalid_tables += invalid.table ? 1U : 0U;
  counters_.invalid_people += invalid.person ? 1U : 0U;
  counters_.invalid_boards += invalid.board ? 1U : 0U;

  if (blur && dirty.area() > 0) {
    const int margin = static_cast<int>(std::ceil(3.0 * config_.blur_px)) + 1;
    const cv::Rect grown = cv::Rect(dirty.x - margin, dirty.y - margin, dirty.width + 2 * margin,
                                    dirty.height + 2 * margin) &
                           cv::Rect(0, 0, ideal_k.width_px, ideal_k.height_px);
    cv::GaussianBlur(canvas(grown), impl.blurred, cv::Size(0, 0), config_.blur_px);
    const cv::Rect inner = dirty - grown.tl();
    impl.blurred(inner).copyTo(target(dirty));
  }

  if (config_.realism.exposure_time_s > 0.0) {
    // The smear of the point that matters, the box's centre (else a point 2 m ahead), stands for the
    // whole frame's: exact for the camera's rotation, which moves every point alike.
    Eigen::Vector3d point(0.0, 0.0, 2.0);
    if (scene.box && scene.box->world_from_box.translation_m.allFinite()) {
      const Eigen::Vector3d box_camera = world_from_camera.inverse().transform(scene.box->world_from_box.translation_m);
      // Only while the box is in view: the smear of a point off to the side grows without bound
      // as it nears the camera's plane, and a box out of view is not what the frame shows.
      const bool in_view = box_camera.z() > config_.near_plane_m &&
                           std::abs(ideal_k.fx_px * box_camera.x() / box_camera.z()) <= ideal_k.width_px &&
                           std::abs(ideal_k.fy_px * box_camera.y() / box_camera.z()) <= ideal_k.height_px;
      if (in_view) point = box_camera;
    }
    impl.motion_blur.apply(target, ci::exposure_smear_px(ideal_k, impl.motion, config_.realism.exposure_time_s, point));
  }
  if (lens) {
    cv::remap(impl.ideal, image, impl.lens.map_xy, impl.lens.map_fraction, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
  }
  if (!impl.shading.empty()) {
    cv::multiply(image, impl.shading, image, 1.0 / 255.0);
  }
  impl.exposure.advance();

  if (config_.noise_sigma > 0.0) {
    std::uniform_int_distribution<int> offset(0, kNoisePaddingPx);
    const int dx = offset(impl.rng);
    const int dy = offset(impl.rng);
    const cv::Rect window(dx, dy, k.width_px, k.height_px);
    cv::add(image, impl.noise_positive(window), image);
    cv::subtract(image, impl.noise_negative(window), image);
  }
}

}  // namespace fogbot::sim
