#include "sim/world/grasp_aid.hpp"

namespace fogbot::sim::world_internal {
namespace {

// Squeezing: the yaw target lies this far inside the measured yaw; opening: this far outside.
constexpr double kSqueezeRad = 0.005;
constexpr double kOpenRad = 0.01;

}  // namespace

GraspEvent GraspAid::update(OdeScene& o, const ActuatorCommand& targets, const std::array<bool, 2>& hand_on_box,
                            int64_t now_us) {
  const std::array<ArmAngles, 2> measured = {o.arm_angles(0), o.arm_angles(1)};
  if (!attached()) {
    const bool squeezing = targets.arm_targets[0].yaw_rad < measured[0].yaw_rad - kSqueezeRad &&
                           targets.arm_targets[1].yaw_rad < measured[1].yaw_rad - kSqueezeRad;
    if (!(hand_on_box[0] && hand_on_box[1] && squeezing)) return GraspEvent::none;
    for (size_t i = 0; i < 2; ++i) {
      grip_[i] = dJointCreateFixed(o.world, nullptr);
      dJointAttach(grip_[i], o.arm[i], o.box);
      dJointSetFixed(grip_[i]);
    }
    attach_time_us_ = now_us;
    return GraspEvent::attached;
  }
  const bool opening = targets.arm_targets[0].yaw_rad > measured[0].yaw_rad + kOpenRad ||
                       targets.arm_targets[1].yaw_rad > measured[1].yaw_rad + kOpenRad;
  if (!opening) return GraspEvent::none;
  for (auto& g : grip_) {
    dJointDestroy(g);
    g = nullptr;
  }
  attach_time_us_ = -1;
  return GraspEvent::detached;
}

}  // namespace fogbot::sim::world_internal
