#pragma once
// Value types shared by the IBVS controller, and the pinhole geometry that links a tag detection, a
// point in the camera frame, and a point in the robot's odometry frame.
//
// Frames (docs/ibvs.md, "Frames and signs"):
//   camera C: x right, y down, z forward along the optical axis (the paper's and OpenCV's convention);
//   robot R:  forward, left, up; the camera sits on the yaw axis and looks forward, so
//             forward = z_c, left = -x_c, up = -y_c;
//   odometry W: the robot's own odometry frame (x, y, heading counter-clockwise from above, height).
#include <array>
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "common/camera_model.hpp"

namespace fogbot::server::ibvs {

/// The robot camera's intrinsics (common/camera_model.hpp, the project's one camera model). The
/// controller works on undistorted features, so the model it is given has no distortion: the server
/// undistorts tag corners before they reach it (server/vision/corner_undistortion.hpp).
using CameraModel = camera::CameraModel;

/// Throws std::invalid_argument unless the model is valid (CameraModel::problem) and has no distortion.
void validate(const CameraModel& camera);

/// One detection of the target tag (or its absence) in one frame. capture_us is the frame's capture
/// time on the server's monotonic clock (the caller maps the robot's clock through clock sync).
struct Features {
  bool visible = false;
  double centre_x_px = 0;
  double centre_y_px = 0;
  double size_px = 0;  // the tag's size in the image: its vertical edges' mean (size_from_corners)
  int tag_id = -1;
  int64_t capture_us = 0;
  /// The view's angle off the tag's normal (off_normal_from_corners), where the corners told it.
  std::optional<double> off_normal_rad;
};

/// The robot's odometry as reported in telemetry (about 20 Hz), time on the server's clock.
struct RobotMotion {
  int64_t time_us = 0;
  double odom_x_m = 0;
  double odom_y_m = 0;
  double odom_heading_rad = 0;
  double height_m = 0;
};

/// A pose of the camera in the odometry frame (the camera is on the yaw axis, so it is the robot's).
struct RobotPose {
  double x_m = 0;
  double y_m = 0;
  double heading_rad = 0;
  double height_m = 0;
};

/// Where the locked tag was seen, in the odometry frame, and which way its face looks: what a search
/// that lost it drives back to (TagSearch, "Returning").
struct TagPlace {
  double x_m = 0;
  double y_m = 0;
  double normal_rad = 0;         // heading of the tag's outward normal (from the tag toward its front)
  bool normal_measured = false;  // from the corners' angle; else the first sighting's line of sight
  bool moving = false;           // the tracker saw the target moving at the last sighting
};

/// The heading of a tag's outward normal, from a sighting: the camera at `camera_pose` saw the tag at
/// (tag_x_m, tag_y_m) and `off_normal_rad` off its normal (off_normal_from_corners' sign: positive
/// with the camera to the right of the normal as it faces the tag). The line of sight from the tag
/// to the camera has heading b; the normal is b - off_normal_rad (wrapped).
double tag_normal_rad(const RobotPose& camera_pose, double tag_x_m, double tag_y_m, double off_normal_rad);

/// The robot's motion between two instants, in the robot frame of the first: what the brief calls the
/// odometry deltas since capture.
struct MotionDelta {
  double forward_m = 0;
  double left_m = 0;
  double yaw_rad = 0;
  double height_m = 0;
};

/// Angle wrapped to (-pi, pi].
double wrap_angle(double angle_rad);

/// The delta from pose `from` to pose `to`, expressed in the robot frame at `from`.
MotionDelta motion_between(const RobotPose& from, const RobotPose& to);

/// Depth of a fronto-parallel tag from its image size: Z = f * tag_size_m / size_px.
double depth_from_size(double size_px, double focal_px, double tag_size_m);

/// The tag centre in the camera frame (X, Y, Z) from a detection: Z from size, X = x Z, Y = y Z with the
/// normalised coordinates x = (u - cx) / fx, y = (v - cy) / fy. Requires size_px > 0.
Eigen::Vector3d camera_point_from_features(const Features& features, const CameraModel& camera,
                                           double tag_size_m);

/// The inverse of camera_point_from_features; keeps visible, tag_id and capture_us from `like`.
/// Requires point.z() > 0.
Features features_from_camera_point(const Eigen::Vector3d& point, const CameraModel& camera,
                                    double tag_size_m, const Features& like);

/// The camera's viewing angle off the tag's normal, about the vertical, from the tag's undistorted
/// corners in libapriltag's order (bottom-left, bottom-right, top-right, top-left of the upright tag).
/// In normalised image coordinates a square tag turned by phi looks cos(phi) as wide as it is high,
/// and its nearer vertical edge is the taller: |phi| = acos(width / height), positive when the right
/// edge is the taller, that is when the camera stands to the right of the tag's normal as it faces
/// the tag (it reaches the normal by moving to its left). nullopt when the two edges differ by less
/// than min_edge_difference of their mean (the sign is then noise: far away or nearly on the normal)
/// or the corners are degenerate.
std::optional<double> off_normal_from_corners(const std::array<Eigen::Vector2d, 4>& corners_px,
                                              const CameraModel& camera, double min_edge_difference);

/// The tag's size feature, in pixels, from its corners in libapriltag's order: the mean length of its
/// two vertical edges (left and right of the upright tag). The robot turns about the vertical, so a
/// tag seen phi off its normal keeps its vertical edges (the nearer one grows as the farther one
/// shrinks) while its horizontal edges shrink by cos(phi): the mean of all four edges reads
/// (1 + cos phi) / 2 of the size at the normal (0.85 at 45 degrees, a depth 17 % too far). On the
/// normal both means are the same, so the target size is unchanged. 0 when a corner is not finite.
double size_from_corners(const std::array<Eigen::Vector2d, 4>& corners_px);

/// A camera-frame point moved into the odometry frame, given the camera pose.
Eigen::Vector3d world_from_camera(const RobotPose& pose, const Eigen::Vector3d& camera_point);

/// An odometry-frame point moved into the camera frame, given the camera pose.
Eigen::Vector3d camera_from_world(const RobotPose& pose, const Eigen::Vector3d& world_point);

/// An odometry-frame vector (a velocity) rotated into the camera frame.
Eigen::Vector3d camera_vector_from_world(const RobotPose& pose, const Eigen::Vector3d& world_vector);

/// What the camera would see after the robot moved by `delta` since capture, for a static target:
/// the brief's "bring the measured features to now" with the odometry deltas since capture.
/// Returns false (and leaves `out` untouched) if the tag would be at or behind the camera.
bool compensate_self_motion(const Features& measured, const MotionDelta& delta,
                            const CameraModel& camera, double tag_size_m, Features& out);

}  // namespace fogbot::server::ibvs
