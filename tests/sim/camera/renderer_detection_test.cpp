// Rendered tags must be found by libapriltag with the right id, and their corners must agree with the
// ground truth (project_tag) within 0.5 px over the paper's range: 0.5 m to 6 m, up to 20 degrees off
// the tag normal.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sim/camera/renderer.hpp"
#include "tests/sim/camera/apriltag_fixture.hpp"

namespace fogbot::sim {
namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

// Camera 0.6 m above the floor looking along world +x; the box straight ahead with its tag face (-x)
// towards the camera, turned by yaw_deg about z, its tag centre at the given distance and height.
struct TagView {
  Pose3 world_from_camera;
  BoxView box;
};

TagView make_setup(double distance_m, double yaw_deg, double lateral_m = 0.0, double tag_height_m = 0.6,
                 int tag_id = 7) {
  TagView setup;
  setup.world_from_camera.rotation = forward_left_up_from_optical();
  setup.world_from_camera.translation_m = Eigen::Vector3d(0.0, 0.0, 0.6);
  setup.box.size_m = Eigen::Vector3d(0.30, 0.36, 0.30);
  setup.box.tag_id = tag_id;
  const Eigen::Matrix3d rotation = Eigen::AngleAxisd(yaw_deg * kDegToRad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  setup.box.world_from_box.rotation = rotation;
  // The tag centre is at box (-0.15, 0, 0); put it at (distance, lateral, height).
  const Eigen::Vector3d tag_centre(distance_m, lateral_m, tag_height_m);
  setup.box.world_from_box.translation_m = tag_centre - rotation * Eigen::Vector3d(-0.15, 0.0, 0.0);
  return setup;
}

struct CornerError {
  bool found = false;
  double max_px = 0.0;
  double mean_px = 0.0;
};

CornerError measure(CameraRenderer& renderer, testing::TagDetector& detector, const TagView& setup,
                    double libapriltag_offset_px = 0.5) {
  SceneView scene;
  scene.box = setup.box;
  const cv::Mat frame = renderer.render(setup.world_from_camera, scene);
  const TagCorners truth = renderer.project_tag(setup.world_from_camera, setup.box);
  CornerError error;
  for (const testing::Detection& detection : detector.detect(frame, libapriltag_offset_px)) {
    if (detection.id != setup.box.tag_id) {
      continue;
    }
    error.found = true;
    for (std::size_t i = 0; i < 4; ++i) {
      const double distance = (detection.corners_px[i] - truth.corners_px[i]).norm();
      error.max_px = std::max(error.max_px, distance);
      error.mean_px += distance / 4.0;
    }
  }
  return error;
}

TEST(RendererDetection, TagFoundWithAccurateCornersFromHalfToSixMetres) {
  CameraRenderer renderer(CameraConfig{});
  testing::TagDetector detector(1.0F);
  std::vector<double> mean_errors_px;
  double worst_px = 0.0;
  // Tag width ~ 600 * 0.16 / Z: 192 px at 0.5 m down to 16 px at 6 m (the paper's range).
  for (const double distance_m : {0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) {
    for (const double yaw_deg : {0.0, 10.0, -20.0, 20.0}) {
      const CornerError error = measure(renderer, detector, make_setup(distance_m, yaw_deg));
      EXPECT_TRUE(error.found) << distance_m << " m, " << yaw_deg << " deg";
      EXPECT_LT(error.max_px, 0.5) << distance_m << " m, " << yaw_deg << " deg, mean " << error.mean_px;
      if (error.found) {
        mean_errors_px.push_back(error.mean_px);
        worst_px = std::max(worst_px, error.max_px);
      }
    }
  }
  ASSERT_FALSE(mean_errors_px.empty());
  std::sort(mean_errors_px.begin(), mean_errors_px.end());
  const double median_px = mean_errors_px[mean_errors_px.size() / 2];
  std::printf("corner error over %zu views: median of per-view mean %.3f px, worst corner %.3f px\n",
              mean_errors_px.size(), median_px, worst_px);
  RecordProperty("median_corner_error_px", std::to_string(median_px));
  RecordProperty("worst_corner_error_px", std::to_string(worst_px));
}

TEST(RendererDetection, OffCentreAndPitchedViewsStayAccurate) {
  CameraRenderer renderer(CameraConfig{});
  testing::TagDetector detector(1.0F);
  // The tag 0.4 m left and 0.25 m below the optical axis at 2 m: x = -600 * 0.4 / 2 = -120 px and
  // y = +75 px from the centre, still inside the frame.
  const CornerError off_centre = measure(renderer, detector, make_setup(2.0, 15.0, 0.4, 0.35, 11));
  EXPECT_TRUE(off_centre.found);
  EXPECT_LT(off_centre.max_px, 0.5);
  // The same tag seen from a camera pitched 10 degrees down about its own x axis.
  TagView pitched = make_setup(1.5, -10.0, -0.2, 0.4, 11);
  pitched.world_from_camera.rotation =
      pitched.world_from_camera.rotation * Eigen::AngleAxisd(-10.0 * kDegToRad, Eigen::Vector3d::UnitX()).toRotationMatrix();
  const CornerError pitched_error = measure(renderer, detector, pitched);
  EXPECT_TRUE(pitched_error.found);
  EXPECT_LT(pitched_error.max_px, 0.5);
}

TEST(RendererDetection, HalfPixelOffsetOfLibapriltagIsWhatSeparatesTheConventions) {
  CameraRenderer renderer(CameraConfig{});
  testing::TagDetector detector(1.0F);
  // With the 0.5 px offset removed the corners agree to a few hundredths of a pixel; without it
  // every corner is off by about (0.5, 0.5), i.e. ~0.7 px (libapriltag's pixel-centre convention).
  const TagView setup = make_setup(1.5, 5.0);
  const CornerError corrected = measure(renderer, detector, setup, 0.5);
  const CornerError raw = measure(renderer, detector, setup, 0.0);
  ASSERT_TRUE(corrected.found);
  ASSERT_TRUE(raw.found);
  EXPECT_LT(corrected.mean_px, 0.2);
  EXPECT_GT(raw.mean_px, 0.5);
  EXPECT_LT(raw.mean_px, 0.9);
}

TEST(RendererDetection, DetectedIdMatchesForSeveralIdsWithBlurAndLowExposure) {
  CameraConfig config;
  config.blur_px = 0.8;
  config.exposure_gain = 0.7;
  CameraRenderer renderer(config);
  testing::TagDetector detector(2.0F);
  for (const int id : {0, 1, 42, 586}) {
    const TagView setup = make_setup(1.2, 8.0, 0.0, 0.6, id);
    const CornerError error = measure(renderer, detector, setup);
    EXPECT_TRUE(error.found) << id;
    EXPECT_LT(error.max_px, 0.5) << id;
  }
}

TEST(RendererDetection, ColourFrameConvertedToGreyIsDetected) {
  CameraConfig config;
  config.color = true;
  CameraRenderer renderer(config);
  testing::TagDetector detector(1.0F);
  const TagView view = make_setup(2.5, -12.0, 0.1, 0.5, 21);
  SceneView scene;
  scene.box = view.box;
  const cv::Mat frame = renderer.render(view.world_from_camera, scene);
  ASSERT_EQ(frame.type(), CV_8UC3);
  cv::Mat grey;
  cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
  const TagCorners truth = renderer.project_tag(view.world_from_camera, view.box);
  const std::vector<testing::Detection> detections = detector.detect(grey);
  ASSERT_EQ(detections.size(), 1U);
  EXPECT_EQ(detections[0].id, 21);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_LT((detections[0].corners_px[i] - truth.corners_px[i]).norm(), 0.5) << i;
  }
}

}  // namespace
}  // namespace fogbot::sim
