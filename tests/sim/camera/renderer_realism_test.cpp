// The realistic camera's effects (camera_realism.hpp), each checked for what it must do to the
// image, and the preset as a whole for determinism and validation. The lens distortion is checked
// where it matters most, by calibration (tests/edge_agent/calibrate) and by the server's
// undistorted detections (tests/server/vision).
#include <cmath>
#include <numbers>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sim/camera/lens_effects.hpp"
#include "sim/camera/renderer.hpp"
#include "sim/camera/tag_texture.hpp"
#include "tests/sim/camera/apriltag_fixture.hpp"

namespace fogbot::sim {
namespace {

Pose3 camera_at_height(double z_m, double yaw_rad = 0.0) {
  Pose3 pose;
  pose.rotation = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix() * forward_left_up_from_optical();
  pose.translation_m = Eigen::Vector3d(0.0, 0.0, z_m);
  return pose;
}

SceneView box_ahead(double distance_m) {
  SceneView scene;
  BoxView box;
  box.world_from_box.translation_m = Eigen::Vector3d(distance_m + 0.15, 0.0, 0.5);
  scene.box = box;
  return scene;
}

// The mean squared horizontal and vertical gradient inside `roi`. Squared, because a linear blur
// keeps the mean absolute gradient across an isolated edge (the step is spread, not lowered) but
// divides its energy by the smear's width: a step H over w pixels has w gradients of H / w.
std::pair<double, double> gradient_energy(const cv::Mat& image, const cv::Rect& roi) {
  cv::Mat dx, dy;
  cv::Sobel(image(roi), dx, CV_32F, 1, 0);
  cv::Sobel(image(roi), dy, CV_32F, 0, 1);
  return {cv::mean(dx.mul(dx))[0], cv::mean(dy.mul(dy))[0]};
}

TEST(CameraRealism, MotionBlurSmearsAlongTheImageMotionOfTheCamerasOwnTurn) {
  CameraConfig config;
  config.noise_sigma = 0;
  config.realism.exposure_time_s = 0.012;
  CameraRenderer blurred(config);
  config.realism.exposure_time_s = 0;
  CameraRenderer sharp(config);
  // Turning at 1 rad/s about the camera's vertical (optical -y is up): every point moves 600 px/s
  // sideways, 600 * 0.012 = 7.2 px during the exposure; nothing moves vertically.
  CameraMotion turn;
  turn.angular_radps = Eigen::Vector3d(0.0, -1.0, 0.0);
  const Eigen::Vector2d smear =
      camera_internal::exposure_smear_px(config.intrinsics, turn, 0.012, Eigen::Vector3d(0.0, 0.0, 2.0));
  EXPECT_NEAR(std::abs(smear.x()), 7.2, 1e-9);
  EXPECT_NEAR(smear.y(), 0.0, 1e-9);
  blurred.set_camera_motion(turn);
  const Pose3 camera = camera_at_height(0.5);
  const cv::Mat a = sharp.render(camera, box_ahead(1.0));
  const cv::Mat b = blurred.render(camera, box_ahead(1.0));
  const cv::Rect tag(260, 180, 120, 120);  // the 96 px tag at 1 m, centred
  // A 7.2 px smear leaves about a quarter of the horizontal gradient's energy (the tag's 12 px bits
  // are wider than the smear); the vertical one loses only at the ends of the horizontal edges.
  const auto [sharp_dx, sharp_dy] = gradient_energy(a, tag);
  const auto [blur_dx, blur_dy] = gradient_energy(b, tag);
  EXPECT_LT(blur_dx, 0.5 * sharp_dx);   // smeared across
  EXPECT_GT(blur_dy, 0.75 * sharp_dy);  // but hardly along
  // A still camera is not blurred, and a non-finite motion counts as none.
  turn.angular_radps.x() = std::nan("");
  blurred.set_camera_motion(turn);
  EXPECT_EQ(cv::norm(blurred.render(camera, box_ahead(1.0)), a, cv::NORM_INF), 0.0);
}

TEST(CameraRealism, ASmearLongerThanTheLongestRenderedIsShortenedAlongItsDirection) {
  // A point 2 cm from the lens and off the axis smears by millions of pixels (the edge once asked
  // OpenCV for 30 GB of border): the blur is that of kMaxSmearPx along the same direction.
  cv::Mat image(48, 64, CV_8UC1);
  cv::randu(image, cv::Scalar(0), cv::Scalar(256));
  cv::Mat huge = image.clone(), capped = image.clone(), short_one = image.clone();
  camera_internal::MotionBlur a, b, c;
  const Eigen::Vector2d direction = Eigen::Vector2d(4.0, 3.0).normalized();
  a.apply(huge, 2e7 * direction);
  b.apply(capped, camera_internal::MotionBlur::kMaxSmearPx * direction);
  c.apply(short_one, 8.0 * direction);
  EXPECT_EQ(huge.size(), image.size());
  EXPECT_EQ(cv::norm(huge, capped, cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(capped, short_one, cv::NORM_INF), 0.0);  // the cap is not a short smear
}

TEST(CameraRealism, VignettingAndTheGradientDarkenTheImageUnevenly) {
  CameraConfig config;
  config.noise_sigma = 0;
  CameraRenderer clean(config);
  config.realism.vignetting = 0.35;
  CameraRenderer lit(config);
  const Pose3 camera = camera_at_height(0.5);
  cv::Mat a, b;
  clean.render(camera, SceneView{}).convertTo(a, CV_32F);
  lit.render(camera, SceneView{}).convertTo(b, CV_32F);
  // At the centre the gain is 1; at the corners 1 - 0.35 = 0.65 (8-bit rounding aside).
  const double centre = cv::mean(b(cv::Rect(310, 230, 20, 20)))[0] / cv::mean(a(cv::Rect(310, 230, 20, 20)))[0];
  const double corner = cv::mean(b(cv::Rect(0, 0, 8, 8)))[0] / cv::mean(a(cv::Rect(0, 0, 8, 8)))[0];
  EXPECT_NEAR(centre, 1.0, 0.02);
  EXPECT_NEAR(corner, 0.66, 0.04);
}

TEST(CameraRealism, AutoExposureBringsALightStepBackWithItsTimeConstant) {
  CameraRealism r;
  r.light_step = 0.35;
  r.light_step_interval_s = 1.0;
  r.auto_exposure_s = 0.5;
  r.frame_period_s = 0.1;
  camera_internal::ExposureState exposure(r, 7);
  // Between steps the camera's gain g follows 1 / L: g += (1/L - g)(1 - e^-0.2) per frame, so the
  // error L g - 1 shrinks by exactly e^-0.2 = 0.819 each frame. At a step the light jumps to a new L
  // in [0.65, 1.35] while g is still between 1 / 1.35 and 1 / 0.65, so the error is at most
  // 1.35 / 0.65 - 1 = 1.08 (and at least 0.65 / 1.35 - 1 = -0.52).
  EXPECT_EQ(exposure.gain(), 1.0);  // until the first step
  double previous_light = exposure.light();
  double previous_error = exposure.gain() - 1.0;
  int decaying = 0, steps = 0;
  for (int frame = 0; frame < 300; ++frame) {
    exposure.advance();
    const double error = exposure.gain() - 1.0;
    if (exposure.light() != previous_light) {
      EXPECT_GE(exposure.light(), 0.65);
      EXPECT_LE(exposure.light(), 1.35);
      EXPECT_LE(error, 1.35 / 0.65 - 1.0 + 1e-9);
      EXPECT_GE(error, 0.65 / 1.35 - 1.0 - 1e-9);
      ++steps;
    } else if (std::abs(previous_error) > 1e-9) {
      EXPECT_NEAR(error / previous_error, std::exp(-0.2), 1e-9);
      ++decaying;
    }
    previous_light = exposure.light();
    previous_error = error;
  }
  EXPECT_GT(steps, 15);  // about one a second over 30 s (the draw gives 20 to 40)
  EXPECT_GT(decaying, 200);
}

TEST(CameraRealism, DistractorsLookLikeTagsButOnlyTheValidOnesDecode) {
  const std::vector<cv::Mat> patterns = camera_internal::distractor_patterns(40, 4, 0, 3);
  ASSERT_EQ(patterns.size(), 40u);
  // Rendered large and sharp, with libapriltag correcting up to 2 bits: only the 4 valid ones decode,
  // none of them as the box's tag 0.
  testing::TagDetector detector;
  std::set<int> found;
  int decoded = 0;
  for (const cv::Mat& pattern : patterns) {
    cv::Mat big;
    cv::resize(pattern, big, cv::Size(200, 200), 0, 0, cv::INTER_NEAREST);
    cv::copyMakeBorder(big, big, 40, 40, 40, 40, cv::BORDER_CONSTANT, cv::Scalar(255));
    const auto detections = detector.detect(big);
    decoded += static_cast<int>(detections.size());
    for (const auto& d : detections) found.insert(d.id);
  }
  EXPECT_EQ(decoded, 4);
  EXPECT_EQ(found.count(0), 0u);
}

TEST(CameraRealism, TheRealisticPresetIsSeededAndEveryBadFieldIsNamed) {
  CameraConfig config = with_camera_preset(CameraConfig{}, CameraPreset::realistic, 0);
  EXPECT_TRUE(config.intrinsics.distorted());
  EXPECT_EQ(config.realism.distractors, 12);
  CameraRenderer a(config), b(config);
  CameraMotion motion;
  motion.angular_radps = Eigen::Vector3d(0.2, -0.5, 0.0);
  const Pose3 camera = camera_at_height(0.5, 0.3);
  for (int frame = 0; frame < 3; ++frame) {
    a.set_camera_motion(motion);
    b.set_camera_motion(motion);
    EXPECT_EQ(cv::norm(a.render(camera, box_ahead(1.5)), b.render(camera, box_ahead(1.5)), cv::NORM_INF), 0.0);
  }
  EXPECT_EQ(parse_camera_preset("real"), CameraPreset::realistic);
  EXPECT_EQ(parse_camera_preset("clean"), CameraPreset::clean);
  EXPECT_FALSE(parse_camera_preset("fancy"));
  auto refused = [](CameraRealism r, const char* field) {
    CameraConfig c;
    c.realism = r;
    try {
      CameraRenderer renderer(c);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what()).find(field) != std::string::npos;
    }
    return false;
  };
  CameraRealism r;
  r.exposure_time_s = 0.2;
  EXPECT_TRUE(refused(r, "exposure_time_s"));
  r = CameraRealism{};
  r.vignetting = 1.0;
  EXPECT_TRUE(refused(r, "vignetting"));
  r = CameraRealism{};
  r.distractors = 2;
  r.valid_distractors = 3;
  EXPECT_TRUE(refused(r, "valid_distractors"));
  r = CameraRealism{};
  r.frame_period_s = 0;
  EXPECT_TRUE(refused(r, "frame_period_s"));
}

TEST(CameraRealism, TheTagSeenThroughTheLensLiesWhereTheModelDistortsIt) {
  // The webcam lens: detections in the rendered image match the distorted truth, and the truth's
  // pinhole corners are what undistortion must give back.
  const CameraConfig config = with_camera_effect(CameraConfig{}, CameraEffect::distortion);
  CameraRenderer renderer(config);
  testing::TagDetector detector;
  // The tag 1.2 m ahead, 0.35 m to the left and 0.2 m up: near the image's upper-left, where the
  // barrel moves it most.
  Pose3 camera = camera_at_height(0.5);
  SceneView scene;
  BoxView box;
  box.world_from_box.translation_m = Eigen::Vector3d(1.35, 0.35, 0.7);
  scene.box = box;
  const cv::Mat image = renderer.render(camera, scene);
  const TagCorners truth = renderer.project_tag(camera, box);
  ASSERT_TRUE(truth.in_image);
  const auto detections = detector.detect(image);
  ASSERT_EQ(detections.size(), 1u);
  double to_distorted = 0, to_pinhole = 0;
  for (std::size_t i = 0; i < 4; ++i) {
    to_distorted = std::max(to_distorted, (detections[0].corners_px[i] - truth.distorted_px[i]).norm());
    to_pinhole = std::max(to_pinhole, (detections[0].corners_px[i] - truth.corners_px[i]).norm());
  }
  EXPECT_LT(to_distorted, 0.8);  // the edges bend a little between the corners: libapriltag fits lines
  EXPECT_GT(to_pinhole, 5.0);    // the lens moved them by several pixels
}

}  // namespace
}  // namespace fogbot::sim
