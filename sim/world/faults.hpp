// Internal to World: the faults injected into the physics. Pushes (explicit, or seeded random ones
// at uniform intervals in a random horizontal direction) are impulses on the chassis centre spread
// over 10 ms; a slope is a gravity tilt about world y; extra box mass changes the box body's mass.
// Floor friction is the contacts' (contacts.hpp) and IMU bias the sensors' (sensor_model.hpp).
#pragma once

#include <cstdint>
#include <random>

#include <Eigen/Core>

#include "sim/scene_config.hpp"
#include "sim/world/ode_scene.hpp"

namespace fogbot::sim::world_internal {

class Pushes {
 public:
  explicit Pushes(const RandomPushConfig& config) : config_(config) {}

  /// Schedules the first random push, if enabled, from now_us (draws from rng).
  void start(int64_t now_us, std::mt19937_64& rng);
  /// Before the physics step at now_us: starts a random push when one is due (then schedules the
  /// next) and applies the force of the push in progress. Returns true when a random push started.
  bool before_step(OdeScene& scene, int64_t now_us, std::mt19937_64& rng);
  /// An impulse on the chassis centre from now_us on, replacing any push in progress. Ignored (false)
  /// when not finite.
  bool push(const Eigen::Vector3d& impulse_ns, int64_t now_us);

 private:
  void schedule_next(int64_t now_us, std::mt19937_64& rng);

  RandomPushConfig config_;
  int64_t next_push_us_ = -1;  // -1: no random push scheduled
  int64_t push_end_us_ = 0;
  Eigen::Vector3d push_force_n_ = Eigen::Vector3d::Zero();
};

/// Gravity with the floor rising towards +x by slope_rad: a component towards -x.
Eigen::Vector3d gravity_on_slope(double slope_rad);

/// Adds mass_kg to the box (a cube of size_m), keeping it kinematic if it is.
void add_box_mass(OdeScene& scene, double mass_kg, double size_m);

}  // namespace fogbot::sim::world_internal
