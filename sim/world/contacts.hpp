// Internal to World: the contacts of one physics step, between the pairs that matter only (wheels
// and chassis with the floor; chassis with the table and the box; box with the floor, the table and
// the hands; hands with the table), and the box's sleep: a box resting on its support with no part
// of the robot near it is disabled (no contacts, no solver rows), since it otherwise costs as much
// as the robot's legs.
#pragma once

#include <array>
#include <cstdint>

#include "sim/world/ode_scene.hpp"

namespace fogbot::sim::world_internal {

/// What touched what in the step.
struct ContactFlags {
  bool chassis_on_floor = false;
  bool box_on_support = false;          ///< touching the table or the floor, or asleep on it
  std::array<bool, 2> hand_on_box{};    ///< only for hands the grasp aid has not attached
};

class Contacts {
 public:
  /// `box_asleep`: the box was built disabled, resting on its support (build_box on the table).
  Contacts(double floor_friction, bool box_asleep);

  /// The floor's Coulomb friction with the wheels, the chassis and the box from the next step on.
  void set_floor_friction(double mu) { floor_mu_ = mu; }

  /// Creates the step's contact joints in scene.contacts (the solver drops them after the step) and
  /// puts the box to sleep or wakes it. `carried`: the carrier holds the box (it neither sleeps nor
  /// collides); `attached`: the grasp aid holds it; now_us: the step's start.
  ContactFlags collide(OdeScene& scene, double arm_length_m, bool carried, bool attached, int64_t now_us);

 private:
  double floor_mu_;
  bool box_asleep_;
  bool box_on_support_;  // the previous step's ContactFlags::box_on_support
};

}  // namespace fogbot::sim::world_internal
