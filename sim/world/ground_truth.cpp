#include "sim/world/ground_truth.hpp"

#include <algorithm>
#include <cmath>

#include "sim/balance_law.hpp"
#include "sim/world/ode_math.hpp"

namespace fogbot::sim::world_internal {

void measure_robot(const OdeScene& o, const RobotModel& model, GroundTruth& t) {
  const Eigen::Matrix3d rc = body_rotation(o.chassis);
  t.chassis_position_m = body_position(o.chassis);
  t.chassis_orientation = Eigen::Quaterniond(rc);
  t.yaw_rad = std::atan2(rc(1, 0), rc(0, 0));
  t.pitch_rad = std::asin(std::clamp(-rc(2, 0), -1.0, 1.0));
  t.roll_rad = std::atan2(rc(2, 1), rc(2, 2));
  t.tilt_rad = std::acos(std::clamp(rc(2, 2), -1.0, 1.0));
  const Eigen::Vector3d heading(std::cos(t.yaw_rad), std::sin(t.yaw_rad), 0.0);
  const Eigen::Vector3d axle = o.axle_midpoint_m();
  t.forward_speed_mps = heading.dot(0.5 * (body_velocity(o.wheel[0]) + body_velocity(o.wheel[1])));
  t.yaw_rate_radps = body_angular_velocity(o.chassis).z();
  // True CoM of the robot's bodies.
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  double total = 0.0;
  for (dBodyID b : {o.chassis, o.thigh, o.shin, o.wheel[0], o.wheel[1], o.arm[0], o.arm[1]}) {
    dMass mass;
    dBodyGetMass(b, &mass);
    weighted += mass.mass * body_position(b);
    total += mass.mass;
  }
  const Eigen::Vector3d pendulum = rc.transpose() * (weighted / total - axle);
  const Eigen::Vector3d up = rc.transpose() * (-o.gravity_mps2.normalized());
  t.true_lean_rad = signed_lean_rad(pendulum, up);
  t.hip_to_axle_m =
      (Eigen::Vector3d(0.0, 0.0, model.hip_z_m) - rc.transpose() * (axle - t.chassis_position_m)).z();
}

void measure_box(const OdeScene& o, GroundTruth& t) {
  t.second_box_present = o.second_box_geom != nullptr;
  t.second_box_position_m = o.second_box_centre_m;
  t.box_present = o.box != nullptr;
  if (!t.box_present) return;
  t.box_position_m = body_position(o.box);
  t.box_orientation = Eigen::Quaterniond(body_rotation(o.box));
}

void BoxSupportTimer::update(bool on_support, double dt_s) {
  on_support_ = on_support;
  if (on_support_) {
    clear_s_ = 0.0;
  } else {
    clear_s_ += dt_s;
    clear_max_s_ = std::max(clear_max_s_, clear_s_);
  }
}

}  // namespace fogbot::sim::world_internal
