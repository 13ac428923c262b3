#include "server/ibvs/geometry.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace fogbot::server::ibvs {

void validate(const CameraModel& camera) {
  camera.validate();
  if (camera.distorted()) {
    throw std::invalid_argument("CameraModel: the controller takes undistorted features: its model has no distortion");
  }
}

double wrap_angle(double angle_rad) {
  const double two_pi = 2.0 * std::numbers::pi;
  double wrapped = std::fmod(angle_rad + std::numbers::pi, two_pi);
  if (wrapped <= 0) wrapped += two_pi;
  return wrapped - std::numbers::pi;
}

MotionDelta motion_between(const RobotPose& from, const RobotPose& to) {
  const double dx = to.x_m - from.x_m;
  const double dy = to.y_m - from.y_m;
  const double c = std::cos(from.heading_rad);
  const double s = std::sin(from.heading_rad);
  return MotionDelta{c * dx + s * dy, -s * dx + c * dy, wrap_angle(to.heading_rad - from.heading_rad),
                     to.height_m - from.height_m};
}

double depth_from_size(double size_px, double focal_px, double tag_size_m) {
  assert(size_px > 0);
  return focal_px * tag_size_m / size_px;
}

Eigen::Vector3d camera_point_from_features(const Features& features, const CameraModel& camera,
                                           double tag_size_m) {
  const double z = depth_from_size(features.size_px, camera.fx_px, tag_size_m);
  const double x = (features.centre_x_px - camera.cx_px) / camera.fx_px;
  const double y = (features.centre_y_px - camera.cy_px) / camera.fy_px;
  return {x * z, y * z, z};
}

Features features_from_camera_point(const Eigen::Vector3d& point, const CameraModel& camera,
                                    double tag_size_m, const Features& like) {
  assert(point.z() > 0);
  Features out = like;
  out.centre_x_px = camera.cx_px + camera.fx_px * point.x() / point.z();
  out.centre_y_px = camera.cy_px + camera.fy_px * point.y() / point.z();
  out.size_px = camera.fx_px * tag_size_m / point.z();
  return out;
}

std::optional<double> off_normal_from_corners(const std::array<Eigen::Vector2d, 4>& corners_px,
                                              const CameraModel& camera, double min_edge_difference) {
  std::array<Eigen::Vector2d, 4> n;
  for (std::size_t i = 0; i < 4; ++i) {
    if (!corners_px[i].allFinite()) return std::nullopt;
    n[i] = {(corners_px[i].x() - camera.cx_px) / camera.fx_px, (corners_px[i].y() - camera.cy_px) / camera.fy_px};
  }
  const Eigen::Vector2d& bottom_left = n[0];
  const Eigen::Vector2d& bottom_right = n[1];
  const Eigen::Vector2d& top_right = n[2];
  const Eigen::Vector2d& top_left = n[3];
  const double left = (top_left - bottom_left).norm();
  const double right = (top_right - bottom_right).norm();
  const double height = 0.5 * (left + right);
  const double width = 0.5 * ((bottom_right - bottom_left).norm() + (top_right - top_left).norm());
  if (!(height > 0) || !(width > 0)) return std::nullopt;
  if (std::abs(right - left) < min_edge_difference * height) return std::nullopt;
  const double magnitude = std::acos(std::clamp(width / height, 0.0, 1.0));
  return right > left ? magnitude : -magnitude;
}

double size_from_corners(const std::array<Eigen::Vector2d, 4>& corners_px) {
  for (const Eigen::Vector2d& corner : corners_px) {
    if (!corner.allFinite()) return 0;
  }
  // libapriltag's order: bottom-left, bottom-right, top-right, top-left.
  return 0.5 * ((corners_px[3] - corners_px[0]).norm() + (corners_px[2] - corners_px[1]).norm());
}

double tag_normal_rad(const RobotPose& camera_pose, double tag_x_m, double tag_y_m, double off_normal_rad) {
  const double line_of_sight_rad = std::atan2(camera_pose.y_m - tag_y_m, camera_pose.x_m - tag_x_m);
  return wrap_angle(line_of_sight_rad - off_normal_rad);
}

Eigen::Vector3d world_from_camera(const RobotPose& pose, const Eigen::Vector3d& camera_point) {
  // Camera to robot axes: forward = z_c, left = -x_c, up = -y_c.
  const double forward = camera_point.z();
  const double left = -camera_point.x();
  const double up = -camera_point.y();
  const double c = std::cos(pose.heading_rad);
  const double s = std::sin(pose.heading_rad);
  return {pose.x_m + c * forward - s * left, pose.y_m + s * forward + c * left, pose.height_m + up};
}

Eigen::Vector3d camera_vector_from_world(const RobotPose& pose, const Eigen::Vector3d& world_vector) {
  const double c = std::cos(pose.heading_rad);
  const double s = std::sin(pose.heading_rad);
  const double forward = c * world_vector.x() + s * world_vector.y();
  const double left = -s * world_vector.x() + c * world_vector.y();
  const double up = world_vector.z();
  return {-left, -up, forward};
}

Eigen::Vector3d camera_from_world(const RobotPose& pose, const Eigen::Vector3d& world_point) {
  const Eigen::Vector3d relative{world_point.x() - pose.x_m, world_point.y() - pose.y_m,
                                 world_point.z() - pose.height_m};
  return camera_vector_from_world(pose, relative);
}

bool compensate_self_motion(const Features& measured, const MotionDelta& delta,
                            const CameraModel& camera, double tag_size_m, Features& out) {
  // The capture pose is the origin; the current pose is the delta expressed in it.
  const RobotPose capture{};
  const RobotPose now{delta.forward_m, delta.left_m, delta.yaw_rad, delta.height_m};
  const Eigen::Vector3d world =
      world_from_camera(capture, camera_point_from_features(measured, camera, tag_size_m));
  const Eigen::Vector3d seen = camera_from_world(now, world);
  if (!(seen.z() > 1e-3)) return false;
  out = features_from_camera_point(seen, camera, tag_size_m, measured);
  return true;
}

}  // namespace fogbot::server::ibvs
