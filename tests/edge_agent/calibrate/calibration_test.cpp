// Calibration recovers a known camera: chessboards rendered by the simulated camera through the
// realistic preset's webcam lens (k1 -0.20, k2 0.06, p1 0.0008, p2 -0.0005, k3 0) at 16 poses that
// tilt the board up to 35 degrees and put it near every edge and corner of the image, with the
// sensor noise of 2 grey levels.
#include "edge_agent/calibrate/calibration.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "sim/camera/renderer.hpp"

namespace fogbot::edge {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

sim::CameraConfig webcam_config() {
  sim::CameraConfig config = sim::with_camera_effect(sim::CameraConfig{}, sim::CameraEffect::distortion);
  config.intrinsics.fx_px = 612.0;  // not the default, so that a fit stuck at 600 would show
  config.intrinsics.fy_px = 610.0;
  config.intrinsics.cx_px = 322.0;
  config.intrinsics.cy_px = 236.0;
  return config;
}

// A 10x7-square board of 30 mm squares (9x6 inner corners), `distance` ahead of the camera, moved
// (right, down) in the camera frame and turned about the camera's x and y axes.
sim::BoardView board_at(const sim::Pose3& world_from_camera, double distance_m, double right_m, double down_m,
                        double tilt_x_deg, double tilt_y_deg) {
  sim::BoardView board;
  board.squares_x = 10;
  board.squares_y = 7;
  board.square_m = 0.03;
  const Eigen::Matrix3d tilt = (Eigen::AngleAxisd(tilt_x_deg * kDeg, Eigen::Vector3d::UnitX()) *
                                Eigen::AngleAxisd(tilt_y_deg * kDeg, Eigen::Vector3d::UnitY()))
                                   .toRotationMatrix();
  board.world_from_board.rotation = world_from_camera.rotation * tilt;
  board.world_from_board.translation_m = world_from_camera.transform(Eigen::Vector3d(right_m, down_m, distance_m));
  return board;
}

struct Pose {
  double distance_m, right_m, down_m, tilt_x_deg, tilt_y_deg;
};

const Pose kPoses[] = {
    {0.55, 0.0, 0.0, 0, 0},        {0.50, -0.12, -0.08, 20, -25}, {0.50, 0.12, -0.08, 20, 25},
    {0.50, -0.12, 0.08, -20, -25}, {0.50, 0.12, 0.08, -20, 25},   {0.70, -0.22, 0.0, 0, 35},
    {0.70, 0.22, 0.0, 0, -35},     {0.70, 0.0, -0.16, 35, 0},     {0.70, 0.0, 0.16, -35, 0},
    {0.45, 0.0, 0.0, 25, 10},      {0.85, -0.25, -0.17, 10, 15},  {0.85, 0.25, -0.17, 10, -15},
    {0.85, -0.25, 0.17, -10, 15},  {0.85, 0.25, 0.17, -10, -15},  {0.60, 0.05, 0.03, -30, 20},
    {0.60, -0.05, -0.03, 30, -20},
};

TEST(Calibration, RecoversAKnownDistortingCameraFromRenderedChessboards) {
  const sim::CameraConfig config = webcam_config();
  sim::CameraRenderer renderer(config);
  sim::Pose3 camera;
  camera.rotation = sim::forward_left_up_from_optical();
  camera.translation_m = Eigen::Vector3d(0.0, 0.0, 1.0);
  const BoardSpec spec{9, 6, 0.03};
  std::vector<std::vector<cv::Point2f>> views;
  double worst_detection_px = 0;
  for (const Pose& p : kPoses) {
    sim::SceneView scene;
    scene.board = board_at(camera, p.distance_m, p.right_m, p.down_m, p.tilt_x_deg, p.tilt_y_deg);
    const cv::Mat image = renderer.render(camera, scene);
    const auto corners = find_board(image, spec);
    if (!corners) continue;
    // The renderer's own truth, for the detector's accuracy (the order may start at either end).
    const std::vector<Eigen::Vector2d> truth = renderer.project_board(camera, *scene.board);
    ASSERT_EQ(truth.size(), corners->size());
    const bool reversed = std::hypot((*corners)[0].x - truth.front().x(), (*corners)[0].y - truth.front().y()) >
                          std::hypot((*corners)[0].x - truth.back().x(), (*corners)[0].y - truth.back().y());
    for (std::size_t i = 0; i < truth.size(); ++i) {
      const Eigen::Vector2d& t = truth[reversed ? truth.size() - 1 - i : i];
      worst_detection_px = std::max(worst_detection_px, std::hypot((*corners)[i].x - t.x(), (*corners)[i].y - t.y()));
    }
    views.push_back(*corners);
  }
  // Every pose shows the whole board: they were chosen so.
  ASSERT_EQ(views.size(), std::size(kPoses));
  EXPECT_LT(worst_detection_px, 0.5);
  const CalibrationResult result = calibrate(views, cv::Size(640, 480), spec);
  const camera::CameraModel& m = result.model;
  const camera::CameraModel& truth = config.intrinsics;
  std::cout << "rms " << result.rms_reprojection_px << " px; fx " << m.fx_px << " fy " << m.fy_px << " cx " << m.cx_px
            << " cy " << m.cy_px << " k1 " << m.k1 << " k2 " << m.k2 << " p1 " << m.p1 << " p2 " << m.p2 << "\n";
  EXPECT_LT(result.rms_reprojection_px, 0.3);
  // Focal lengths within 1 %, the principal point within 2 px.
  EXPECT_NEAR(m.fx_px, truth.fx_px, 0.01 * truth.fx_px);
  EXPECT_NEAR(m.fy_px, truth.fy_px, 0.01 * truth.fy_px);
  EXPECT_NEAR(m.cx_px, truth.cx_px, 2.0);
  EXPECT_NEAR(m.cy_px, truth.cy_px, 2.0);
  // The coefficients within the bounds of docs/hardware.md (k1 and k2 trade against each other, so
  // their bounds are wider than what the lens's effect in pixels allows, checked below).
  EXPECT_NEAR(m.k1, truth.k1, 0.02);
  EXPECT_NEAR(m.k2, truth.k2, 0.05);
  EXPECT_NEAR(m.p1, truth.p1, 0.001);
  EXPECT_NEAR(m.p2, truth.p2, 0.001);
  // What matters: how far the fitted lens moves each pixel (its undistorted position minus itself),
  // against the true lens, over the whole image (this lens shifts the corners by 38 px).
  double worst_px = 0, largest_shift_px = 0;
  for (double u = 0; u < 640; u += 16) {
    for (double v = 0; v < 480; v += 16) {
      const camera::Point2 a = camera::undistort_pixel(truth, {u, v});
      const camera::Point2 b = camera::undistort_pixel(m, {u, v});
      largest_shift_px = std::max(largest_shift_px, std::hypot(a.x - u, a.y - v));
      worst_px = std::max(worst_px, std::hypot(a.x - b.x, a.y - b.y));
    }
  }
  std::cout << "largest lens shift " << largest_shift_px << " px, worst difference of the fitted lens " << worst_px
            << " px\n";
  EXPECT_LT(worst_px, 0.5);
}

TEST(Calibration, TooFewViewsAndBadBoardsAreRefused) {
  const BoardSpec spec{9, 6, 0.03};
  EXPECT_THROW(calibrate({}, cv::Size(640, 480), spec), std::invalid_argument);
  EXPECT_THROW((BoardSpec{1, 6, 0.03}.validate()), std::invalid_argument);
  EXPECT_THROW((BoardSpec{9, 6, 0}.validate()), std::invalid_argument);
  EXPECT_FALSE(find_board(cv::Mat(480, 640, CV_8UC1, cv::Scalar(128)), spec).has_value());
  EXPECT_FALSE(find_board(cv::Mat(), spec).has_value());
  EXPECT_EQ(spec.describe(), "9x6 inner corners, 30.0 mm squares");
}

}  // namespace
}  // namespace fogbot::edge
