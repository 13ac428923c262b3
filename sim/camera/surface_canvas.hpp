// Internal: solid, shaded surfaces drawn over the frame as filled convex polygons: the Lambert shading
// of the scene's one light, and the visible faces of cuboids, prisms (the person's cylinders) and
// discs (a head), clipped and projected with geometry.hpp.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "sim/camera/renderer.hpp"

namespace fogbot::sim::camera_internal {

/// Shade of a surface with this world normal: ambient 0.55 plus diffuse 0.45 max(0, n . light).
double lambert(const Eigen::Vector3d& normal_world);

/// A colour for a surface of the given BGR reflectance and shading, in the frame's channel layout
/// (BT.601 luma for a grey frame).
cv::Scalar surface_colour(const cv::Vec3d& reflectance_bgr, double shade, double gain, bool color);

/// Draws over `canvas` from the camera at camera_from_world, and keeps in `dirty` the rectangle of
/// every pixel it drew.
struct SurfaceCanvas {
  const CameraConfig& config;
  double exposure_gain;
  const Pose3& camera_from_world;
  cv::Mat& canvas;
  cv::Rect dirty;  ///< union of the pixels drawn over the background

  /// A flat convex polygon of `count` world points in one colour.
  void fill(const Eigen::Vector3d* corners_world, int count, const cv::Scalar& colour);
  /// True when the surface through point_world with this outward normal faces the camera.
  bool faces_camera(const Eigen::Vector3d& point_world, const Eigen::Vector3d& normal_world) const;
  /// A cuboid given by its centre and half extents in an object frame, visible faces only.
  void cuboid(const Pose3& world_from_object, const Eigen::Vector3d& centre, const Eigen::Vector3d& half,
              const cv::Vec3d& reflectance_bgr);
  /// A vertical cylinder (z from z0 to z1 in the object frame) as a prism, visible faces only.
  void cylinder(const Pose3& world_from_object, double radius_m, double z0_m, double z1_m,
                const cv::Vec3d& reflectance_bgr);
  /// A sphere as a disc shaded as a surface facing the camera (skipped when too close to draw).
  void sphere(const Eigen::Vector3d& centre_world, double radius_m, const cv::Vec3d& reflectance_bgr);
};

}  // namespace fogbot::sim::camera_internal
