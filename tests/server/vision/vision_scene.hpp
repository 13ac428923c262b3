#pragma once
// Test scenes for the vision tests and benchmark: a camera at a fixed height looking along the world
// +x axis at a tagged box, rendered by fogbot::sim::CameraRenderer, which also gives the ground truth.
#include <array>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>

#include "sim/camera/renderer.hpp"

namespace fogbot::server::vision::testing {

/// Where the tag is relative to the camera.
struct TagPlacement {
  double distance_m = 2.0;  // along the optical axis, camera to tag centre
  double lateral_m = 0.0;   // to the camera's left (world +y)
  double vertical_m = 0.0;  // above the optical axis
  double yaw_deg = 0.0;     // tag turned about the vertical axis: angle between view and tag normal
  int tag_id = 7;
  double tag_size_m = 0.16;
};

struct RenderedTag {
  cv::Mat gray;                                // 640x480 CV_8UC1
  bool visible = false;                        // all four corners in the image
  std::array<cv::Point2f, 4> truth_px{};       // libapriltag corner order, OpenCV pixel centres, undistorted
  cv::Point2f truth_centre_px{};
};

class Scene {
 public:
  /// noise_sigma: grey levels of sensor noise (the renderer's default is 2); blur_px: Gaussian
  /// defocus sigma in pixels (0 = sharp).
  explicit Scene(double noise_sigma = 2.0, uint64_t seed = 1, double blur_px = 0.0);
  /// Any camera, e.g. with the realistic preset's effects (its lens included: truth_px stays in
  /// undistorted pixels, the frame is what the lens makes).
  explicit Scene(const sim::CameraConfig& config);
  /// The camera's own motion during the next frames' exposure (motion blur).
  void set_motion(const sim::CameraMotion& motion) { renderer_.set_camera_motion(motion); }
  const sim::CameraConfig& config() const { return renderer_.config(); }
  RenderedTag render(const TagPlacement& placement);
  /// A frame with no box in view.
  cv::Mat render_empty();

 private:
  sim::Pose3 camera_pose() const;
  sim::CameraRenderer renderer_;
};

/// JPEG (quality 0..100) of a grey image.
std::vector<uint8_t> encode_jpeg(const cv::Mat& gray, int quality = 90);

/// Median over the four corners of the distance between detected and true corners (same order).
double median_corner_error_px(const std::array<cv::Point2f, 4>& detected, const std::array<cv::Point2f, 4>& truth);

/// The sequence of the benchmark and of the ROI tests: approaching the tag from start_m to end_m in
/// frames steps, swaying sideways (sway_m amplitude) and turning up to max_yaw_deg.
std::vector<TagPlacement> approach_sequence(int frames, double start_m = 6.0, double end_m = 0.5,
                                            double sway_m = 0.3, double max_yaw_deg = 20.0);

}  // namespace fogbot::server::vision::testing
