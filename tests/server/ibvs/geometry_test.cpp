#include "server/ibvs/geometry.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "server/ibvs/motion_history.hpp"

namespace fogbot::server::ibvs {
namespace {

// The corners of a 0.16 m tag `depth_m` ahead of the default camera, turned about the vertical by
// phi so that its right edge comes nearer for phi > 0 (the camera to the right of the tag's normal),
// in libapriltag's order: bottom-left, bottom-right, top-right, top-left.
std::array<Eigen::Vector2d, 4> turned_tag(double depth_m, double phi_rad, double x_m = 0) {
  const CameraModel camera;
  const double h = 0.08;
  const std::array<Eigen::Vector2d, 4> tag{{{-h, h}, {h, h}, {h, -h}, {-h, -h}}};  // x right, y down
  std::array<Eigen::Vector2d, 4> out;
  for (std::size_t i = 0; i < 4; ++i) {
    const double x = x_m + tag[i].x() * std::cos(phi_rad);
    const double z = depth_m - tag[i].x() * std::sin(phi_rad);
    out[i] = {camera.cx_px + camera.fx_px * x / z, camera.cy_px + camera.fy_px * tag[i].y() / z};
  }
  return out;
}

TEST(Geometry, TheSizeFeatureIsTheVerticalEdgesWhichDoNotShrinkOffTheNormal) {
  // A 0.16 m tag 0.45 m ahead (the grasp's camera-to-tag distance): 600 * 0.16 / 0.45 = 213.3 px on
  // the normal. Turned by phi its vertical edges stand at 0.45 -+ 0.08 sin(phi): their mean is
  // 213.3 * 0.45^2 / (0.45^2 - (0.08 sin phi)^2), 0.4 % over at 30 degrees and 1.6 % over at 45.
  // The four edges' mean falls with the horizontal edges' cos(phi): (1 + cos phi) / 2, 0.93 at 30
  // and 0.85 at 45, whose depth reads 7 % and 17 % too far.
  const double deg = std::numbers::pi / 180.0;
  const double on_normal_px = 600.0 * 0.16 / 0.45;
  for (double phi_deg : {0.0, 30.0, -30.0, 45.0, -45.0}) {
    SCOPED_TRACE(testing::Message() << phi_deg << " deg");
    const auto corners = turned_tag(0.45, phi_deg * deg);
    const double lean = 0.08 * std::sin(phi_deg * deg);
    const double expected = on_normal_px * 0.45 * 0.45 / (0.45 * 0.45 - lean * lean);
    EXPECT_NEAR(size_from_corners(corners), expected, 0.01 * on_normal_px);
    EXPECT_NEAR(size_from_corners(corners) / on_normal_px, 1.0, 0.02);
    double four_edges = 0;
    for (std::size_t i = 0; i < 4; ++i) four_edges += 0.25 * (corners[(i + 1) % 4] - corners[i]).norm();
    EXPECT_NEAR(four_edges / on_normal_px, (1 + std::cos(phi_deg * deg)) / 2, 0.02);
  }
  // A corner that is not finite: no size.
  auto broken = turned_tag(0.45, 0);
  broken[2].x() = std::nan("");
  EXPECT_EQ(size_from_corners(broken), 0.0);
}

TEST(Geometry, TheAngleOffTheTagsNormalFromItsCorners) {
  const CameraModel camera;
  const double deg = std::numbers::pi / 180.0;
  // (Angles whose edges differ by 2 % at least at these depths: 0.16 m sin(phi) / 3 m >= 0.02.)
  for (double phi_deg : {-50.0, -30.0, 30.0, 40.0, 50.0}) {
    for (double depth : {0.8, 2.0, 3.0}) {
      SCOPED_TRACE(testing::Message() << phi_deg << " deg at " << depth << " m");
      const auto phi = off_normal_from_corners(turned_tag(depth, phi_deg * deg), camera, 0.02);
      ASSERT_TRUE(phi.has_value());
      EXPECT_NEAR(*phi / deg, phi_deg, 3.0);  // width / height is cos(phi) up to perspective
    }
  }
  // Off the image centre (0.3 m to the right at 2 m): the angle is the one between the tag's normal
  // and the line of sight, 40 degrees less the 8.5 degrees the line of sight is off the optical axis.
  const double line_of_sight_deg = std::atan2(0.3, 2.0) / deg;
  EXPECT_NEAR(*off_normal_from_corners(turned_tag(2.0, 40 * deg, 0.3), camera, 0.02) / deg, 40.0 - line_of_sight_deg,
              3.0);
}

TEST(Geometry, NoAngleWhereTheEdgesCannotTellItsSide) {
  const CameraModel camera;
  const double deg = std::numbers::pi / 180.0;
  // On the normal; and 10 degrees off it 6 m away (the edges differ by 0.5 %, under the 2 % asked).
  EXPECT_FALSE(off_normal_from_corners(turned_tag(2.0, 0.0), camera, 0.02).has_value());
  EXPECT_FALSE(off_normal_from_corners(turned_tag(6.0, 10 * deg), camera, 0.02).has_value());
  EXPECT_TRUE(off_normal_from_corners(turned_tag(6.0, 10 * deg), camera, 0.001).has_value());
  // Degenerate corners: all in one point, or not finite.
  std::array<Eigen::Vector2d, 4> point;
  point.fill(Eigen::Vector2d(100, 100));
  EXPECT_FALSE(off_normal_from_corners(point, camera, 0.0).has_value());
  auto bad = turned_tag(2.0, 30 * deg);
  bad[2].x() = std::nan("");
  EXPECT_FALSE(off_normal_from_corners(bad, camera, 0.02).has_value());
}

TEST(Geometry, DepthFromSizeAtTheGraspSpot) {
  // Z = f s / px = 600 * 0.16 / 192 = 0.5 m; at 16 px: 6 m (the paper's range).
  EXPECT_DOUBLE_EQ(depth_from_size(192, 600, 0.16), 0.5);
  EXPECT_DOUBLE_EQ(depth_from_size(16, 600, 0.16), 6.0);
}

TEST(Geometry, CameraPointRoundTrip) {
  // u = 379.5, v = 179.5, size 96 px: Z = 1 m, x = 60/600 = 0.1, y = -0.1: P = (0.1, -0.1, 1).
  const CameraModel camera;
  Features f{true, 379.5, 179.5, 96.0, 3, 42, std::nullopt};
  const Eigen::Vector3d p = camera_point_from_features(f, camera, 0.16);
  EXPECT_TRUE(p.isApprox(Eigen::Vector3d{0.1, -0.1, 1.0}));
  const Features back = features_from_camera_point(p, camera, 0.16, f);
  EXPECT_NEAR(back.centre_x_px, 379.5, 1e-9);
  EXPECT_NEAR(back.centre_y_px, 179.5, 1e-9);
  EXPECT_NEAR(back.size_px, 96.0, 1e-9);
  EXPECT_EQ(back.tag_id, 3);
  EXPECT_EQ(back.capture_us, 42);
}

TEST(Geometry, WorldFrameAxes) {
  // Robot at (1, 2) facing +y (heading pi/2), camera height 0.5. A point 1 m ahead, 0.2 m right
  // (x_c = 0.2) and 0.1 m below (y_c = 0.1) is at world (1 + 0.2, 2 + 1, 0.4).
  const RobotPose pose{1.0, 2.0, std::numbers::pi / 2, 0.5};
  const Eigen::Vector3d w = world_from_camera(pose, Eigen::Vector3d{0.2, 0.1, 1.0});
  EXPECT_TRUE(w.isApprox(Eigen::Vector3d{1.2, 3.0, 0.4}, 1e-12)) << w.transpose();
  EXPECT_TRUE(camera_from_world(pose, w).isApprox(Eigen::Vector3d{0.2, 0.1, 1.0}, 1e-12));
}

TEST(Geometry, MotionBetweenInTheFirstFrame) {
  // From (0, 0, heading pi/2) to (-0.5, 1, heading pi/2 + 0.1), height +0.05: in the first robot frame
  // that is 1 m forward, 0.5 m left, 0.1 rad, 0.05 m.
  const MotionDelta d = motion_between(RobotPose{0, 0, std::numbers::pi / 2, 0.5},
                                       RobotPose{-0.5, 1.0, std::numbers::pi / 2 + 0.1, 0.55});
  EXPECT_NEAR(d.forward_m, 1.0, 1e-12);
  EXPECT_NEAR(d.left_m, 0.5, 1e-12);
  EXPECT_NEAR(d.yaw_rad, 0.1, 1e-12);
  EXPECT_NEAR(d.height_m, 0.05, 1e-12);
  EXPECT_NEAR(wrap_angle(3 * std::numbers::pi), std::numbers::pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, 1e-12);
}

TEST(Geometry, CompensateSelfMotionForwardYawHeight) {
  // Tag on the axis at 2 m (size 48 px). After driving 1 m forward it is at 1 m: size 96 px, still centred.
  const CameraModel camera;
  const Features measured{true, 319.5, 239.5, 48.0, 1, 0, std::nullopt};
  Features out;
  ASSERT_TRUE(compensate_self_motion(measured, MotionDelta{1.0, 0, 0, 0}, camera, 0.16, out));
  EXPECT_NEAR(out.size_px, 96.0, 1e-9);
  EXPECT_NEAR(out.centre_x_px, 319.5, 1e-9);
  // Turning left by atan(0.1) moves it right: X = 2 sin(a), Z = 2 cos(a) -> x = tan(a) = 0.1 -> u =
  // 319.5 + 60 = 379.5.
  ASSERT_TRUE(compensate_self_motion(measured, MotionDelta{0, 0, std::atan(0.1), 0}, camera, 0.16, out));
  EXPECT_NEAR(out.centre_x_px, 379.5, 1e-9);
  // Rising by 0.2 m puts it below: Y = 0.2, y = 0.1 -> v = 239.5 + 60 = 299.5.
  ASSERT_TRUE(compensate_self_motion(measured, MotionDelta{0, 0, 0, 0.2}, camera, 0.16, out));
  EXPECT_NEAR(out.centre_y_px, 299.5, 1e-9);
  // Driving past it: behind the camera, refused.
  EXPECT_FALSE(compensate_self_motion(measured, MotionDelta{2.5, 0, 0, 0}, camera, 0.16, out));
}

TEST(Geometry, BadCameraModel) {
  CameraModel camera;
  camera.fx_px = 0;
  EXPECT_THROW(validate(camera), std::invalid_argument);
  camera = CameraModel{};
  camera.cx_px = 700;
  EXPECT_THROW(validate(camera), std::invalid_argument);
  camera = CameraModel{};
  camera.height_px = 0;
  EXPECT_THROW(validate(camera), std::invalid_argument);
  EXPECT_NO_THROW(validate(CameraModel{}));
}

TEST(MotionHistory, InterpolatesAndClamps) {
  // Samples at 0 s (x 0, heading 3.1) and 0.1 s (x 0.1, heading -3.1): at 0.05 s x = 0.05 and the
  // heading goes the short way through pi (wrap: 3.1 + 0.5 * 0.083 = 3.1416 ~ pi).
  MotionHistory h;
  EXPECT_EQ(h.add(RobotMotion{0, 0.0, 0.0, 3.1, 0.5}), MotionHistory::AddResult::added);
  EXPECT_EQ(h.add(RobotMotion{100'000, 0.1, 0.0, -3.1, 0.6}), MotionHistory::AddResult::added);
  EXPECT_EQ(h.add(RobotMotion{100'000, 0.2, 0.0, 0.0, 0.6}), MotionHistory::AddResult::out_of_order);
  EXPECT_EQ(h.add(RobotMotion{200'000, std::nan(""), 0.0, 0.0, 0.6}), MotionHistory::AddResult::not_finite);
  RobotPose p;
  EXPECT_EQ(h.pose_at(50'000, p), PoseLookup::interpolated);
  EXPECT_NEAR(p.x_m, 0.05, 1e-12);
  EXPECT_NEAR(std::abs(p.heading_rad), std::numbers::pi, 1e-3);
  EXPECT_NEAR(p.height_m, 0.55, 1e-12);
  EXPECT_EQ(h.pose_at(-1, p), PoseLookup::clamped_old);
  EXPECT_EQ(h.pose_at(300'000, p), PoseLookup::clamped_new);
  EXPECT_NEAR(p.x_m, 0.1, 1e-12);
  // Forward speed: 0.1 m in 0.1 s, heading about +-pi (facing -x) so forward is -1 m/s... the robot
  // moved +x while facing -x: -0.1 / 0.1 = -1 m/s (approximately, cos(3.1) = -0.9991).
  EXPECT_NEAR(h.newest_forward_speed_mps(), -0.9991, 1e-3);
}

TEST(MotionHistory, IsBounded) {
  // 1000 samples into a 128-slot ring: 128 kept, the oldest is sample 872.
  MotionHistory h;
  for (int k = 0; k < 1000; ++k) h.add(RobotMotion{k * 50'000, k * 0.01, 0, 0, 0.5});
  EXPECT_EQ(h.size(), MotionHistory::capacity);
  RobotPose p;
  EXPECT_EQ(h.pose_at(0, p), PoseLookup::clamped_old);
  EXPECT_NEAR(p.x_m, 8.72, 1e-9);
  EXPECT_EQ(h.newest().time_us, 999 * 50'000);
}

}  // namespace
}  // namespace fogbot::server::ibvs

namespace fogbot::server::ibvs {
namespace {

TEST(Geometry, TheTagsNormalFromTheLineOfSightAndTheAngleOffIt) {
  // The camera at the origin heading 0 and a tag 2 m ahead at (2, 0), seen 0.5 rad off its normal
  // with the camera to the right of the normal (off_normal_from_corners' positive sign, turned_tag
  // above): the line of sight back to the camera is pi, the normal pi - 0.5. The normal's ray from
  // the tag passes on the camera's left (+y): the camera reaches it by moving left, as the sign says.
  const double normal = tag_normal_rad(RobotPose{0, 0, 0, 0.5}, 2.0, 0.0, 0.5);
  EXPECT_NEAR(normal, std::numbers::pi - 0.5, 1e-12);
  EXPECT_GT(std::sin(normal), 0.0);
  // The same sighting from the robot at (1, 1) heading -pi/2 with the tag 2 m ahead at (1, -1):
  // line of sight pi/2, normal pi/2 - 0.5. At -0.5 off, the tag at (2, 0) gives pi + 0.5, wrapped
  // to -pi + 0.5; a tag at (-2, 0) (line of sight 0) gives 0.5.
  EXPECT_NEAR(tag_normal_rad(RobotPose{1, 1, -std::numbers::pi / 2, 0.5}, 1.0, -1.0, 0.5),
              std::numbers::pi / 2 - 0.5, 1e-12);
  EXPECT_NEAR(tag_normal_rad(RobotPose{0, 0, 0, 0.5}, 2.0, 0.0, -0.5), -std::numbers::pi + 0.5, 1e-12);
  EXPECT_NEAR(tag_normal_rad(RobotPose{0, 0, 0, 0.5}, -2.0, 0.0, -0.5), 0.5, 1e-12);
}

}  // namespace
}  // namespace fogbot::server::ibvs
