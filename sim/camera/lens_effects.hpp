// Internal: the realistic camera's image-plane effects, applied after the scene is painted into an
// ideal pinhole image: motion blur along the camera's own image motion during the exposure, the lens
// distortion (a remap of the ideal image through the model: each output pixel samples the ideal image
// at its undistorted position), the uneven lighting (one gain map: vignetting and a gradient), and
// the light steps with the auto exposure that follows them. docs/camera.md, "Realism".
#pragma once

#include <cstdint>
#include <random>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sim/camera/renderer.hpp"

namespace fogbot::sim::camera_internal {

/// The ideal image the painter draws into, and the remap from the output (distorted) image into it.
/// Without distortion the ideal image is the output and the maps are empty.
struct LensMap {
  CameraIntrinsics ideal;  ///< pinhole; with distortion grown by the margins the lens pulls in
  cv::Mat map_xy;          ///< CV_16SC2 (cv::convertMaps), empty without distortion
  cv::Mat map_fraction;    ///< CV_16UC1
};
/// Throws nothing for a model CameraModel::problem() accepts.
LensMap make_lens_map(const CameraIntrinsics& model);

/// The pixel displacement, over an exposure of exposure_s, of the scene point at point_camera
/// (camera frame) as the camera moves with `motion`: d(u)/dt = fx (dX Z - X dZ) / Z^2 with the point's
/// velocity relative to the camera -v - w x P. Zero when the point is not in front.
Eigen::Vector2d exposure_smear_px(const CameraIntrinsics& pinhole, const CameraMotion& motion, double exposure_s,
                                  const Eigen::Vector3d& point_camera);

/// A linear motion blur: the mean of the image shifted along the displacement (up to 32 samples,
/// integer shifts, borders replicated). Nothing for a displacement under half a pixel; one longer
/// than kMaxSmearPx is shortened to it along its direction, which bounds the work and the memory.
class MotionBlur {
 public:
  static constexpr double kMaxSmearPx = 64.0;
  void apply(cv::Mat& image, const Eigen::Vector2d& displacement_px);

 private:
  cv::Mat padded_, sum_;
};

/// The vignetting and gradient as one gain map (CV_8U or CV_8UC3, 255 = no change), or empty.
cv::Mat make_shading(const CameraIntrinsics& k, const CameraRealism& realism, uint64_t seed, bool color);

/// The scene's light level and the auto exposure's gain, frame by frame: the light steps by a seeded
/// factor at seeded times, and the gain follows it with a first-order lag, so that the image is off
/// its level by light * gain right after a step and back at it a few time constants later.
class ExposureState {
 public:
  ExposureState(const CameraRealism& realism, uint64_t seed);
  /// What the frame being rendered is multiplied by (1 without light steps).
  [[nodiscard]] double gain() const { return light_ * camera_gain_; }
  /// The room's light level (1 until the first step).
  [[nodiscard]] double light() const { return light_; }
  /// After each frame: advances one frame period.
  void advance();

 private:
  CameraRealism realism_;
  std::mt19937_64 rng_;
  double time_s_ = 0, next_step_s_ = 0;
  double light_ = 1, camera_gain_ = 1;
};

}  // namespace fogbot::sim::camera_internal
