// Internal to World: conversions between ODE's arrays and Eigen, and the rotations the world's
// construction and views use.
#pragma once

#include <cmath>
#include <numbers>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <ode/ode.h>

namespace fogbot::sim::world_internal {

inline Eigen::Matrix3d rot_y(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitY()).toRotationMatrix(); }
inline Eigen::Matrix3d rot_z(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

inline Eigen::Matrix3d body_rotation(dBodyID body) {
  const dReal* r = dBodyGetRotation(body);  // 3x4 row-major
  Eigen::Matrix3d m;
  m << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
  return m;
}

inline Eigen::Vector3d body_position(dBodyID body) {
  const dReal* p = dBodyGetPosition(body);
  return {p[0], p[1], p[2]};
}

inline Eigen::Vector3d body_velocity(dBodyID body) {
  const dReal* v = dBodyGetLinearVel(body);
  return {v[0], v[1], v[2]};
}

inline Eigen::Vector3d body_angular_velocity(dBodyID body) {
  const dReal* w = dBodyGetAngularVel(body);
  return {w[0], w[1], w[2]};
}

inline void set_body_rotation(dBodyID body, const Eigen::Matrix3d& m) {
  dMatrix3 r;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) r[4 * i + j] = m(i, j);
    r[4 * i + 3] = 0.0;
  }
  dBodySetRotation(body, r);
}

inline void set_body_pose(dBodyID body, const Eigen::Vector3d& p, const Eigen::Matrix3d& r) {
  dBodySetPosition(body, p.x(), p.y(), p.z());
  set_body_rotation(body, r);
}

/// Rotation of `child` relative to `parent` about their common y axis.
inline double relative_angle_y(dBodyID parent, dBodyID child) {
  const Eigen::Matrix3d rel = body_rotation(parent).transpose() * body_rotation(child);
  return std::atan2(rel(0, 2), rel(0, 0));
}

/// The angle in [-pi, pi].
inline double wrap_pi(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

}  // namespace fogbot::sim::world_internal
