// Internal to World: the box in the carrier's hands. While the person holds it, the box is a
// kinematic body that follows Carrier's path on the carrier's own timeline, which stands still while
// the next step would bring the box closer than keep_clear_m to the robot (a person does not walk
// into it); the person turns the tag face toward the robot, rate-limited, and lets go
// release_after_attach_s after the grasp aid attached the robot's hands.
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "sim/carrier.hpp"
#include "sim/world/ode_scene.hpp"

namespace fogbot::sim::world_internal {

class CarriedBox {
 public:
  /// `box_yaw_rad`: the box's yaw when the scene starts.
  CarriedBox(const CarrierConfig& config, uint64_t seed, double box_yaw_rad);

  /// Where the person holds the box when the scene starts.
  Eigen::Vector3d start_position_m() const { return carrier_.box_position(0); }

  /// Moves the held box through the next physics step (before the solver); lets go once the hands
  /// have been attached (attach_time_us >= 0) for release_after_attach_s at now_us.
  void before_step(OdeScene& scene, int64_t now_us, int64_t attach_time_us);

  /// The robot committed to a grasp: the person dodges if configured (Carrier::on_grasp_committed).
  void on_grasp_committed() { carrier_.on_grasp_committed(carrier_time_us_); }

  bool holding() const { return holding_; }
  /// Where the person's hands are now (the box's position while held).
  Eigen::Vector3d hands_position_m() const { return carrier_.box_position(carrier_time_us_); }
  /// The yaw the person gave the box.
  double box_yaw_rad() const { return yaw_rad_; }

 private:
  Carrier carrier_;
  bool holding_ = true;
  double yaw_rad_;              // the held box's yaw, turned toward the robot
  int64_t carrier_time_us_ = 0;  // the carrier's own timeline: it stands still while kept clear
};

}  // namespace fogbot::sim::world_internal
