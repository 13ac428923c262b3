// Internal to World: the attachment aid of the grasp. Simulated contact alone cannot hold a box
// between two spheres through a lift, so when both hands touch the box in the same physics step
// while both arms squeeze (their yaw targets inside their measured yaw), a fixed joint per hand
// attaches the box; it lets go when either arm's target opens beyond its measured yaw. The arm
// sequencer still decides from servo effort alone whether it holds the box (arm_motion.hpp).
#pragma once

#include <array>
#include <cstdint>

#include "sim/balance_law.hpp"
#include "sim/world/ode_scene.hpp"

namespace fogbot::sim::world_internal {

/// What update() did.
enum class GraspEvent : uint8_t { none, attached, detached };

class GraspAid {
 public:
  /// Attaches or detaches the box (which must exist) after a physics step at now_us, given which
  /// hands touched it in that step (ignored while attached) and the arms' current targets.
  GraspEvent update(OdeScene& scene, const ActuatorCommand& targets, const std::array<bool, 2>& hand_on_box,
                    int64_t now_us);

  bool attached() const { return grip_[0] != nullptr; }
  /// When the box was attached; -1 while it is not.
  int64_t attach_time_us() const { return attach_time_us_; }

 private:
  std::array<dJointID, 2> grip_{};  // owned by the ODE world; destroyed here on detach
  int64_t attach_time_us_ = -1;
};

}  // namespace fogbot::sim::world_internal
