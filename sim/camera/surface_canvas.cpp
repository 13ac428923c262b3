#include "sim/camera/surface_canvas.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include <opencv2/imgproc.hpp>

#include "sim/camera/background.hpp"
#include "sim/camera/geometry.hpp"

namespace fogbot::sim::camera_internal {
namespace {

constexpr double kAmbient = 0.55;
constexpr double kDiffuse = 0.45;
constexpr int kCylinderSides = 16;

const Eigen::Vector3d& light_direction_world() {
  static const Eigen::Vector3d direction = Eigen::Vector3d(-0.5, 0.3, 0.8).normalized();
  return direction;
}

}  // namespace

double lambert(const Eigen::Vector3d& normal_world) {
  return kAmbient + kDiffuse * std::max(0.0, normal_world.dot(light_direction_world()));
}

cv::Scalar surface_colour(const cv::Vec3d& reflectance_bgr, double shade, double gain, bool color) {
  const double scale = kWhiteRadianceLevels * shade * gain;
  if (color) {
    return {std::min(255.0, reflectance_bgr[0] * scale), std::min(255.0, reflectance_bgr[1] * scale),
            std::min(255.0, reflectance_bgr[2] * scale)};
  }
  // ITU-R BT.601 luma, as cv::cvtColor(BGR2GRAY) computes it for the background.
  const double luma = 0.114 * reflectance_bgr[0] + 0.587 * reflectance_bgr[1] + 0.299 * reflectance_bgr[2];
  return cv::Scalar::all(std::min(255.0, luma * scale));
}

void SurfaceCanvas::fill(const Eigen::Vector3d* corners_world, int count, const cv::Scalar& colour) {
  Polygon3 polygon;
  for (int i = 0; i < count; ++i) {
    polygon.push(camera_from_world.transform(corners_world[i]));
  }
  const Polygon2 screen = to_screen(config.intrinsics, polygon, config.near_plane_m);
  if (screen.empty()) {
    return;
  }
  fill_convex(canvas, screen, colour);
  dirty |= covering_rect(screen, canvas.size(), 1);
}

bool SurfaceCanvas::faces_camera(const Eigen::Vector3d& point_world, const Eigen::Vector3d& normal_world) const {
  const Eigen::Vector3d camera_position = -(camera_from_world.rotation.transpose() * camera_from_world.translation_m);
  return normal_world.dot(point_world - camera_position) < 0.0;
}

void SurfaceCanvas::cuboid(const Pose3& world_from_object, const Eigen::Vector3d& centre,
                           const Eigen::Vector3d& half, const cv::Vec3d& reflectance_bgr) {
  for (int axis = 0; axis < 3; ++axis) {
    for (int sign = -1; sign <= 1; sign += 2) {
      Eigen::Vector3d normal = Eigen::Vector3d::Zero();
      normal[axis] = sign;
      const int u_axis = (axis + 1) % 3;
      const int v_axis = (axis + 2) % 3;
      std::array<Eigen::Vector3d, 4> corners;
      const double us[4] = {-1, 1, 1, -1};
      const double vs[4] = {-1, -1, 1, 1};
      for (std::size_t i = 0; i < 4; ++i) {
        Eigen::Vector3d local = centre;
        local[axis] = centre[axis] + sign * half[axis];
        local[u_axis] = centre[u_axis] + us[i] * half[u_axis];
        local[v_axis] = centre[v_axis] + vs[i] * half[v_axis];
        corners[i] = world_from_object.transform(local);
      }
      const Eigen::Vector3d normal_world = world_from_object.rotation * normal;
      const Eigen::Vector3d face_centre = world_from_object.transform(centre + half[axis] * normal);
      if (!faces_camera(face_centre, normal_world)) {
        continue;
      }
      fill(corners.data(), 4, surface_colour(reflectance_bgr, lambert(normal_world), exposure_gain, config.color));
    }
  }
}

void SurfaceCanvas::cylinder(const Pose3& world_from_object, double radius_m, double z0_m, double z1_m,
                             const cv::Vec3d& reflectance_bgr) {
  std::array<Eigen::Vector3d, kCylinderSides> bottom;
  std::array<Eigen::Vector3d, kCylinderSides> top;
  for (int i = 0; i < kCylinderSides; ++i) {
    const double angle = 2.0 * std::numbers::pi * i / kCylinderSides;
    const Eigen::Vector3d rim(radius_m * std::cos(angle), radius_m * std::sin(angle), 0.0);
    bottom[static_cast<std::size_t>(i)] = world_from_object.transform(rim + Eigen::Vector3d(0, 0, z0_m));
    top[static_cast<std::size_t>(i)] = world_from_object.transform(rim + Eigen::Vector3d(0, 0, z1_m));
  }
  for (int i = 0; i < kCylinderSides; ++i) {
    const auto a = static_cast<std::size_t>(i);
    const auto b = static_cast<std::size_t>((i + 1) % kCylinderSides);
    const double mid_angle = 2.0 * std::numbers::pi * (i + 0.5) / kCylinderSides;
    const Eigen::Vector3d normal_world =
        world_from_object.rotation * Eigen::Vector3d(std::cos(mid_angle), std::sin(mid_angle), 0.0);
    const Eigen::Vector3d face_centre = 0.25 * (bottom[a] + bottom[b] + top[a] + top[b]);
    if (!faces_camera(face_centre, normal_world)) {
      continue;
    }
    const Eigen::Vector3d quad[4] = {bottom[a], bottom[b], top[b], top[a]};
    fill(quad, 4, surface_colour(reflectance_bgr, lambert(normal_world), exposure_gain, config.color));
  }
  for (int cap = 0; cap < 2; ++cap) {
    const Eigen::Vector3d normal_world = world_from_object.rotation * Eigen::Vector3d(0, 0, cap == 0 ? -1.0 : 1.0);
    const auto& rim = cap == 0 ? bottom : top;
    Eigen::Vector3d centre = Eigen::Vector3d::Zero();
    for (const auto& point : rim) {
      centre += point / kCylinderSides;
    }
    if (faces_camera(centre, normal_world)) {
      fill(rim.data(), kCylinderSides, surface_colour(reflectance_bgr, lambert(normal_world), exposure_gain, config.color));
    }
  }
}

void SurfaceCanvas::sphere(const Eigen::Vector3d& centre_world, double radius_m, const cv::Vec3d& reflectance_bgr) {
  const Eigen::Vector3d centre_camera = camera_from_world.transform(centre_world);
  if (centre_camera.z() - radius_m < config.near_plane_m) {
    return;  // too close to draw as a disc; a head this close fills the view anyway
  }
  const Eigen::Vector2d centre_px = project(config.intrinsics, centre_camera);
  const double radius_px = config.intrinsics.fx_px * radius_m / centre_camera.z();
  const double w = config.intrinsics.width_px;
  const double h = config.intrinsics.height_px;
  if (centre_px.x() + radius_px < -1 || centre_px.x() - radius_px > w || centre_px.y() + radius_px < -1 ||
      centre_px.y() - radius_px > h || radius_px > 4.0 * (w + h)) {
    return;
  }
  // Lit from the light direction on average: the disc gets the shade of a surface facing the camera.
  const Eigen::Vector3d towards_camera_world = -(camera_from_world.rotation.transpose() * centre_camera.normalized());
  constexpr int kShiftBits = 4;
  constexpr double kScale = 1 << kShiftBits;
  cv::circle(canvas, cv::Point(static_cast<int>(std::lround(centre_px.x() * kScale)), static_cast<int>(std::lround(centre_px.y() * kScale))),
             static_cast<int>(std::lround(radius_px * kScale)),
             surface_colour(reflectance_bgr, lambert(towards_camera_world), exposure_gain, config.color), cv::FILLED,
             cv::LINE_AA, kShiftBits);
  const cv::Rect rect(static_cast<int>(std::floor(centre_px.x() - radius_px)) - 1,
                      static_cast<int>(std::floor(centre_px.y() - radius_px)) - 1,
                      static_cast<int>(std::ceil(2.0 * radius_px)) + 3, static_cast<int>(std::ceil(2.0 * radius_px)) + 3);
  dirty |= rect & cv::Rect(0, 0, canvas.cols, canvas.rows);
}

}  // namespace fogbot::sim::camera_internal
