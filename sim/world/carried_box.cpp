#include "sim/world/carried_box.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "sim/world/ode_math.hpp"

namespace fogbot::sim::world_internal {

CarriedBox::CarriedBox(const CarrierConfig& config, uint64_t seed, double box_yaw_rad)
    : carrier_(config, seed), yaw_rad_(box_yaw_rad) {}

void CarriedBox::before_step(OdeScene& o, int64_t now_us, int64_t attach_time_us) {
  if (!holding_) return;
  const CarrierConfig& config = carrier_.config();
  const Eigen::Vector3d now = carrier_.box_position(carrier_time_us_);
  Eigen::Vector3d next = carrier_.box_position(carrier_time_us_ + kPhysicsStepUs);
  const Eigen::Vector3d axle = o.axle_midpoint_m();
  bool blocked = false;
  if (config.keep_clear_m > 0.0) {
    const double d_now = (now - axle).head<2>().norm();
    const double d_next = (next - axle).head<2>().norm();
    blocked = d_next < config.keep_clear_m && d_next < d_now;
  }
  if (blocked) {
    next = now;  // stands and waits for the robot to make room
  } else {
    carrier_time_us_ += kPhysicsStepUs;
  }
  const Eigen::Vector3d velocity = (next - now) / kPhysicsStepS;
  dBodySetPosition(o.box, now.x(), now.y(), now.z());
  dBodySetLinearVel(o.box, velocity.x(), velocity.y(), velocity.z());
  // The person turns the tag face (the box's -x face) toward the robot, rate-limited.
  double yaw_rate = 0.0;
  if (config.face_robot_radps > 0.0) {
    const double wanted = std::atan2(now.y() - axle.y(), now.x() - axle.x());
    const double error = wrap_pi(wanted - yaw_rad_);
    const double limit = config.face_robot_radps * kPhysicsStepS;
    const double turn = std::clamp(error, -limit, limit);
    yaw_rad_ = wrap_pi(yaw_rad_ + turn);
    yaw_rate = turn / kPhysicsStepS;
  }
  dBodySetAngularVel(o.box, 0.0, 0.0, yaw_rate);
  set_body_rotation(o.box, rot_z(yaw_rad_));
  if (attach_time_us >= 0 &&
      now_us - attach_time_us >= static_cast<int64_t>(config.release_after_attach_s * 1e6)) {
    dBodySetDynamic(o.box);
    holding_ = false;
  }
}

}  // namespace fogbot::sim::world_internal
