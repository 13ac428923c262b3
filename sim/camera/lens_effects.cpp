#include "sim/camera/lens_effects.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

namespace fogbot::sim::camera_internal {
namespace {

constexpr int kMaxBlurSamples = 32;
constexpr int kLensMarginPx = 2;  // beyond the farthest pulled-in pixel, for the bilinear taps

}  // namespace

LensMap make_lens_map(const CameraIntrinsics& model) {
  LensMap lens;
  lens.ideal = model.pinhole();
  if (!model.distorted()) return lens;
  // The undistorted positions of the output's border: barrel distortion pulls them from outside the
  // pinhole image, so the ideal image is grown to hold them.
  double x_min = 0, y_min = 0, x_max = model.width_px - 1.0, y_max = model.height_px - 1.0;
  auto reach = [&](double u, double v) {
    const camera::Point2 p = camera::undistort_pixel(model, {u, v});
    x_min = std::min(x_min, p.x);
    x_max = std::max(x_max, p.x);
    y_min = std::min(y_min, p.y);
    y_max = std::max(y_max, p.y);
  };
  for (int u = 0; u < model.width_px; u += 4) {
    reach(u, 0);
    reach(u, model.height_px - 1.0);
  }
  for (int v = 0; v < model.height_px; v += 4) {
    reach(0, v);
    reach(model.width_px - 1.0, v);
  }
  reach(model.width_px - 1.0, model.height_px - 1.0);
  const int left = static_cast<int>(std::ceil(-x_min)) + kLensMarginPx;
  const int top = static_cast<int>(std::ceil(-y_min)) + kLensMarginPx;
  const int right = static_cast<int>(std::ceil(x_max - (model.width_px - 1.0))) + kLensMarginPx;
  const int bottom = static_cast<int>(std::ceil(y_max - (model.height_px - 1.0))) + kLensMarginPx;
  lens.ideal.width_px = std::min(camera::kMaxImageSidePx, model.width_px + left + right);
  lens.ideal.height_px = std::min(camera::kMaxImageSidePx, model.height_px + top + bottom);
  lens.ideal.cx_px += left;
  lens.ideal.cy_px += top;
  cv::Mat map(model.height_px, model.width_px, CV_32FC2);
  for (int v = 0; v < model.height_px; ++v) {
    auto* row = map.ptr<cv::Vec2f>(v);
    for (int u = 0; u < model.width_px; ++u) {
      const camera::Point2 p = camera::undistort_pixel(model, {static_cast<double>(u), static_cast<double>(v)});
      row[u] = cv::Vec2f(static_cast<float>(p.x + left), static_cast<float>(p.y + top));
    }
  }
  cv::convertMaps(map, cv::noArray(), lens.map_xy, lens.map_fraction, CV_16SC2);
  return lens;
}

Eigen::Vector2d exposure_smear_px(const CameraIntrinsics& k, const CameraMotion& motion, double exposure_s,
                                  const Eigen::Vector3d& p) {
  if (!(p.z() > 1e-3) || !motion.linear_mps.allFinite() || !motion.angular_radps.allFinite()) {
    return Eigen::Vector2d::Zero();
  }
  const Eigen::Vector3d dp = -motion.linear_mps - motion.angular_radps.cross(p);
  const double z2 = p.z() * p.z();
  return exposure_s * Eigen::Vector2d(k.fx_px * (dp.x() * p.z() - p.x() * dp.z()) / z2,
                                      k.fy_px * (dp.y() * p.z() - p.y() * dp.z()) / z2);
}

void MotionBlur::apply(cv::Mat& image, const Eigen::Vector2d& displacement_px) {
  const double raw_length = displacement_px.norm();
  if (!(raw_length >= 0.5)) return;
  // Longer smears along the same direction: past kMaxSmearPx nothing is left to detect, and the
  // border below grows with the smear (a point 2 cm from the lens asked for 30 GB).
  const double length = std::min(raw_length, kMaxSmearPx);
  const Eigen::Vector2d d = displacement_px * (length / raw_length);
  const int samples = std::clamp(static_cast<int>(std::ceil(length)) + 1, 2, kMaxBlurSamples);
  const int pad = static_cast<int>(std::ceil(0.5 * std::max(std::abs(d.x()), std::abs(d.y())))) + 1;
  cv::copyMakeBorder(image, padded_, pad, pad, pad, pad, cv::BORDER_REPLICATE);
  const int depth = CV_16U;
  sum_.create(image.size(), CV_MAKETYPE(depth, image.channels()));
  sum_.setTo(cv::Scalar::all(0));
  for (int i = 0; i < samples; ++i) {
    // Sample positions spread over the exposure, centred on the frame's time.
    const double t = static_cast<double>(i) / (samples - 1) - 0.5;
    const int dx = static_cast<int>(std::lround(t * d.x()));
    const int dy = static_cast<int>(std::lround(t * d.y()));
    cv::add(sum_, padded_(cv::Rect(pad - dx, pad - dy, image.cols, image.rows)), sum_, cv::noArray(), sum_.type());
  }
  sum_.convertTo(image, image.type(), 1.0 / samples);
}

cv::Mat make_shading(const CameraIntrinsics& k, const CameraRealism& r, uint64_t seed, bool color) {
  if (r.vignetting <= 0.0 && r.light_gradient <= 0.0) return {};
  std::mt19937_64 rng(seed ^ 0x5851F42D4C957F2DULL);
  const double angle = std::uniform_real_distribution<double>(0.0, 2.0 * std::numbers::pi)(rng);
  const double cx = 0.5 * (k.width_px - 1.0);
  const double cy = 0.5 * (k.height_px - 1.0);
  const double half_diagonal = std::hypot(cx + 0.5, cy + 0.5);
  cv::Mat gain(k.height_px, k.width_px, CV_64F);
  double peak = 0;
  for (int v = 0; v < k.height_px; ++v) {
    auto* row = gain.ptr<double>(v);
    for (int u = 0; u < k.width_px; ++u) {
      const double rho = std::hypot(u - cx, v - cy) / half_diagonal;  // 1 at the corners
      const double along = ((u - cx) * std::cos(angle) + (v - cy) * std::sin(angle)) / half_diagonal;
      row[u] = (1.0 - r.vignetting * rho * rho) * (1.0 + r.light_gradient * along);
      peak = std::max(peak, row[u]);
    }
  }
  cv::Mat shading;
  gain.convertTo(shading, CV_8U, 255.0 / peak);  // the brightest pixel keeps its level
  if (color) cv::cvtColor(shading, shading, cv::COLOR_GRAY2BGR);
  return shading;
}

ExposureState::ExposureState(const CameraRealism& realism, uint64_t seed)
    : realism_(realism), rng_(seed ^ 0x2F2F8E5A1B3C4D5EULL) {
  next_step_s_ = std::exponential_distribution<double>(1.0 / realism_.light_step_interval_s)(rng_);
}

void ExposureState::advance() {
  if (realism_.light_step <= 0.0) return;
  time_s_ += realism_.frame_period_s;
  if (time_s_ >= next_step_s_) {
    light_ = std::uniform_real_distribution<double>(1.0 - realism_.light_step, 1.0 + realism_.light_step)(rng_);
    next_step_s_ = time_s_ + std::exponential_distribution<double>(1.0 / realism_.light_step_interval_s)(rng_);
  }
  if (realism_.auto_exposure_s > 0.0) {
    camera_gain_ += (1.0 / light_ - camera_gain_) * (1.0 - std::exp(-realism_.frame_period_s / realism_.auto_exposure_s));
  }
}

}  // namespace fogbot::sim::camera_internal
