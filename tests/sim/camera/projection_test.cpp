// Pinhole projection, poses, ground-truth tag corners and configuration checks, by hand arithmetic.
#include <cmath>
#include <filesystem>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sim/camera/renderer.hpp"

namespace fogbot::sim {
namespace {

TEST(Projection, KnownPointsByHandArithmetic) {
  const CameraIntrinsics k;
  // On the optical axis: the principal point (319.5, 239.5).
  EXPECT_DOUBLE_EQ(project(k, {0.0, 0.0, 2.0}).x(), 319.5);
  EXPECT_DOUBLE_EQ(project(k, {0.0, 0.0, 2.0}).y(), 239.5);
  // (0.1, -0.2, 2): u = 600 * 0.1 / 2 + 319.5 = 349.5, v = 600 * -0.2 / 2 + 239.5 = 179.5.
  EXPECT_DOUBLE_EQ(project(k, {0.1, -0.2, 2.0}).x(), 349.5);
  EXPECT_DOUBLE_EQ(project(k, {0.1, -0.2, 2.0}).y(), 179.5);
  // Other intrinsics: fx 500, fy 400, c (100, 50); (1, 1, 4): u = 125 + 100, v = 100 + 50.
  CameraIntrinsics other;
  other.fx_px = 500;
  other.fy_px = 400;
  other.cx_px = 100;
  other.cy_px = 50;
  EXPECT_DOUBLE_EQ(project(other, {1.0, 1.0, 4.0}).x(), 225.0);
  EXPECT_DOUBLE_EQ(project(other, {1.0, 1.0, 4.0}).y(), 150.0);
}

TEST(Projection, PointsNotInFrontGiveNaN) {
  const CameraIntrinsics k;
  EXPECT_TRUE(std::isnan(project(k, {0.0, 0.0, 0.0}).x()));
  EXPECT_TRUE(std::isnan(project(k, {0.5, 0.5, -1.0}).y()));
}

TEST(Pose, OpticalAxesInTheBodyFrame) {
  const Eigen::Matrix3d r = forward_left_up_from_optical();
  // Optical z (forward) is body +x, optical x (right) is body -y, optical y (down) is body -z.
  EXPECT_TRUE(r.col(2).isApprox(Eigen::Vector3d(1, 0, 0)));
  EXPECT_TRUE(r.col(0).isApprox(Eigen::Vector3d(0, -1, 0)));
  EXPECT_TRUE(r.col(1).isApprox(Eigen::Vector3d(0, 0, -1)));
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
}

TEST(Pose, ComposeAndInvert) {
  Pose3 a_from_b;
  a_from_b.rotation = Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  a_from_b.translation_m = Eigen::Vector3d(1, 2, 3);
  // Rz(90) maps (1, 0, 0) to (0, 1, 0); plus (1, 2, 3) gives (1, 3, 3).
  EXPECT_TRUE(a_from_b.transform({1, 0, 0}).isApprox(Eigen::Vector3d(1, 3, 3)));
  const Pose3 identity = a_from_b * a_from_b.inverse();
  EXPECT_TRUE(identity.rotation.isApprox(Eigen::Matrix3d::Identity()));
  EXPECT_LT(identity.translation_m.norm(), 1e-12);
  EXPECT_TRUE(a_from_b.inverse().transform({1, 3, 3}).isApprox(Eigen::Vector3d(1, 0, 0)));
}

// Camera 0.5 m up looking along +x; an unrotated 0.3 m box centred 2 m ahead at the camera's height.
// The tag face is at x = 2 - 0.15 = 1.85, so the tag centre is on the optical axis at depth 1.85.
struct FacingSetup {
  Pose3 camera;
  BoxView box;
  FacingSetup() {
    camera.rotation = forward_left_up_from_optical();
    camera.translation_m = Eigen::Vector3d(0, 0, 0.5);
    box.size_m = Eigen::Vector3d(0.3, 0.3, 0.3);
    box.world_from_box.translation_m = Eigen::Vector3d(2.0, 0.0, 0.5);
  }
};

TEST(ProjectTag, CornersInLibapriltagOrderByHandArithmetic) {
  const FacingSetup setup;
  const CameraRenderer renderer(CameraConfig{});
  const TagCorners corners = renderer.project_tag(setup.camera, setup.box);
  ASSERT_TRUE(corners.in_front);
  EXPECT_TRUE(corners.in_image);
  EXPECT_NEAR(corners.centre_px.x(), 319.5, 1e-9);
  EXPECT_NEAR(corners.centre_px.y(), 239.5, 1e-9);
  // Half edge 0.08 m at depth 1.85 m: 600 * 0.08 / 1.85 = 25.9459 px.
  const double h = 600.0 * 0.08 / 1.85;
  // bottom-left, bottom-right, top-right, top-left on screen.
  const Eigen::Vector2d expected[4] = {
      {319.5 - h, 239.5 + h}, {319.5 + h, 239.5 + h}, {319.5 + h, 239.5 - h}, {319.5 - h, 239.5 - h}};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(corners.corners_px[i].x(), expected[i].x(), 1e-9) << i;
    EXPECT_NEAR(corners.corners_px[i].y(), expected[i].y(), 1e-9) << i;
  }
}

TEST(ProjectTag, TurnedBoxShortensTheNearSide) {
  FacingSetup setup;
  // Box yawed +30 deg about its centre: the box's +y axis becomes (-sin 30, cos 30, 0), so the tag's
  // left edge (box +y side) lies at depth 2 - 0.15 cos 30 - 0.08 sin 30 = 1.830 m and the right edge
  // at 1.910 m: vertical edges of 600 * 0.16 / 1.830 = 52.45 px and 600 * 0.16 / 1.910 = 50.26 px.
  setup.box.world_from_box.rotation = Eigen::AngleAxisd(std::numbers::pi / 6.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const CameraRenderer renderer(CameraConfig{});
  const TagCorners corners = renderer.project_tag(setup.camera, setup.box);
  ASSERT_TRUE(corners.in_front);
  const double left_px = (corners.corners_px[0] - corners.corners_px[3]).norm();
  const double right_px = (corners.corners_px[1] - corners.corners_px[2]).norm();
  EXPECT_GT(left_px, right_px);
  EXPECT_NEAR(left_px, 600.0 * 0.16 / (2.0 - 0.15 * std::cos(std::numbers::pi / 6.0) - 0.04), 1e-6);
  EXPECT_NEAR(right_px, 600.0 * 0.16 / (2.0 - 0.15 * std::cos(std::numbers::pi / 6.0) + 0.04), 1e-6);
}

TEST(ProjectTag, BehindTheCameraIsNotInFront) {
  FacingSetup setup;
  setup.box.world_from_box.translation_m = Eigen::Vector3d(-2.0, 0.0, 0.5);
  const CameraRenderer renderer(CameraConfig{});
  const TagCorners corners = renderer.project_tag(setup.camera, setup.box);
  EXPECT_FALSE(corners.in_front);
  EXPECT_FALSE(corners.in_image);
  EXPECT_TRUE(std::isnan(corners.corners_px[0].x()));
}

TEST(ProjectTag, BesideTheImageIsInFrontButNotInImage) {
  FacingSetup setup;
  // 1.5 m to the left at 1.85 m depth: u = 319.5 - 600 * 1.5 / 1.85 = -167 px, outside.
  setup.box.world_from_box.translation_m = Eigen::Vector3d(2.0, 1.5, 0.5);
  const CameraRenderer renderer(CameraConfig{});
  const TagCorners corners = renderer.project_tag(setup.camera, setup.box);
  EXPECT_TRUE(corners.in_front);
  EXPECT_FALSE(corners.in_image);
  EXPECT_NEAR(corners.centre_px.x(), 319.5 - 600.0 * 1.5 / 1.85, 1e-9);
}

TEST(Config, BadIntrinsicsRejected) {
  const auto rejects = [](auto mutate) {
    CameraConfig config;
    mutate(config.intrinsics);
    EXPECT_THROW(CameraRenderer{config}, std::invalid_argument);
    EXPECT_THROW(config.intrinsics.validate(), std::invalid_argument);
  };
  rejects([](CameraIntrinsics& k) { k.width_px = 0; });
  rejects([](CameraIntrinsics& k) { k.height_px = 10; });
  rejects([](CameraIntrinsics& k) { k.width_px = 9000; });
  rejects([](CameraIntrinsics& k) { k.fx_px = 0.0; });
  rejects([](CameraIntrinsics& k) { k.fy_px = -600.0; });
  rejects([](CameraIntrinsics& k) { k.fx_px = std::nan(""); });
  rejects([](CameraIntrinsics& k) { k.cx_px = 640.0; });   // beyond the last pixel centre + 0.5
  rejects([](CameraIntrinsics& k) { k.cy_px = -1.0; });
  EXPECT_NO_THROW(CameraIntrinsics{}.validate());
}

TEST(Config, BadRendererSettingsRejected) {
  const auto rejects = [](auto mutate) {
    CameraConfig config;
    mutate(config);
    EXPECT_THROW(CameraRenderer{config}, std::invalid_argument);
  };
  rejects([](CameraConfig& c) { c.noise_sigma = -1.0; });
  rejects([](CameraConfig& c) { c.noise_sigma = 51.0; });
  rejects([](CameraConfig& c) { c.blur_px = -0.1; });
  rejects([](CameraConfig& c) { c.blur_px = 11.0; });
  rejects([](CameraConfig& c) { c.exposure_gain = 0.0; });
  rejects([](CameraConfig& c) { c.exposure_gain = 9.0; });
  rejects([](CameraConfig& c) { c.exposure_gain = std::nan(""); });
  rejects([](CameraConfig& c) { c.near_plane_m = 0.0; });
  rejects([](CameraConfig& c) { c.background_camera_height_m = 0.0; });
  rejects([](CameraConfig& c) { c.background_wall_distance_m = 0.4; });
  CameraRenderer renderer(CameraConfig{});
  EXPECT_THROW(renderer.set_exposure_gain(0.0), std::invalid_argument);
  EXPECT_THROW(renderer.set_exposure_gain(-1.0), std::invalid_argument);
  EXPECT_NO_THROW(renderer.set_exposure_gain(1.5));
  EXPECT_DOUBLE_EQ(renderer.config().exposure_gain, 1.5);
}

TEST(WritePng, WritesGreyAndColourAndRefusesBadInput) {
  const std::filesystem::path directory = std::filesystem::temp_directory_path();
  const std::string grey_path = (directory / "fogbot_camera_test_grey.png").string();
  const std::string colour_path = (directory / "fogbot_camera_test_colour.png").string();
  EXPECT_TRUE(write_png(cv::Mat(8, 8, CV_8UC1, cv::Scalar(100)), grey_path));
  EXPECT_TRUE(write_png(cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), colour_path));
  EXPECT_GT(std::filesystem::file_size(grey_path), 0U);
  EXPECT_FALSE(write_png(cv::Mat(), grey_path));
  EXPECT_FALSE(write_png(cv::Mat(8, 8, CV_32FC1, cv::Scalar(0.5)), grey_path));
  EXPECT_FALSE(write_png(cv::Mat(8, 8, CV_8UC1), "/nonexistent-directory/frame.png"));
  std::filesystem::remove(grey_path);
  std::filesystem::remove(colour_path);
}

}  // namespace
}  // namespace fogbot::sim
