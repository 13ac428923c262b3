// Internal to World: the simulator's true state for GroundTruth, measured on the ODE bodies (never
// seen by the controller), and the box's time clear of every support, which decides whether a
// pickup succeeded.
#pragma once

#include "sim/robot_model.hpp"
#include "sim/world.hpp"
#include "sim/world/ode_scene.hpp"

namespace fogbot::sim::world_internal {

/// Fills the robot's fields of `truth`: the chassis pose and angles, speeds, the true lean (from the
/// bodies' CoM and the axle) and the hip-to-axle height.
void measure_robot(const OdeScene& scene, const RobotModel& model, GroundTruth& truth);

/// Fills the box's pose in `truth` (box_present false without a box).
void measure_box(const OdeScene& scene, GroundTruth& truth);

/// The box's contact with its supports over time.
class BoxSupportTimer {
 public:
  /// After a physics step of dt_s: the box touched (or rested on) the table or the floor, or was held
  /// by the carrier.
  void update(bool on_support, double dt_s);

  bool on_support() const { return on_support_; }
  /// Continuous time clear of every support, and the longest such interval so far.
  double clear_s() const { return clear_s_; }
  double clear_max_s() const { return clear_max_s_; }

 private:
  bool on_support_ = true;
  double clear_s_ = 0.0;
  double clear_max_s_ = 0.0;
};

}  // namespace fogbot::sim::world_internal
