#include "sim/world.hpp"

#include <cmath>
#include <optional>
#include <random>

#include "sim/value_range.hpp"
#include "sim/world/carried_box.hpp"
#include "sim/world/contacts.hpp"
#include "sim/world/faults.hpp"
#include "sim/world/grasp_aid.hpp"
#include "sim/world/ground_truth.hpp"
#include "sim/world/ode_scene.hpp"
#include "sim/world/renderer_views.hpp"
#include "sim/world/sensor_model.hpp"
#include "sim/world/servos.hpp"

namespace fogbot::sim {

using namespace world_internal;

// The parts are built in this order, and the world's random generator is drawn in a fixed order
// (IMU noise at control ticks, then pushes), so a seed gives one behaviour.
struct World::Parts {
  explicit Parts(const SceneConfig& config)
      : ode(config.solver_iterations),
        rng(config.seed),
        contacts(config.floor_friction, config.box == BoxPlacement::table),
        pushes(config.pushes) {}

  OdeScene ode;
  std::mt19937_64 rng;  // IMU noise and random pushes
  Contacts contacts;
  Pushes pushes;
  GraspAid grasp;
  std::optional<CarriedBox> carried;  // BoxPlacement::carrier
  std::optional<SensorModel> sensors;  // once the robot is built
  BoxSupportTimer support;
};

World::World(const SceneConfig& config) : config_(config), controller_(config.controller) {
  config_.validate();
  parts_ = std::make_unique<Parts>(config_);
  Parts& p = *parts_;
  p.ode.ode_random_seed = static_cast<unsigned long>(config_.seed);
  p.ode.set_gravity(gravity_on_slope(config_.slope_rad));
  const StartPose start = build_robot(p.ode, config_);
  configure_servos(p.ode);
  if (config_.box != BoxPlacement::none) {
    std::optional<Eigen::Vector3d> held_at;
    if (config_.box == BoxPlacement::carrier) {
      p.carried.emplace(config_.carrier, config_.seed ^ 0x9e3779b97f4a7c15ULL, config_.box_yaw_rad);
      held_at = p.carried->start_position_m();
    }
    build_box(p.ode, config_, held_at);
  }
  build_second_box(p.ode, config_);
  p.sensors.emplace(p.ode);
  if (config_.camera) {
    CameraConfig camera = config_.camera_config;
    camera.seed = config_.seed;
    renderer_ = std::make_unique<CameraRenderer>(camera);
  }
  actuators_.knee_target_rad = start.knee_rad;
  actuators_.hip_target_rad = start.hip_rad;
  actuators_.arm_targets = {config_.controller.arms.idle, config_.controller.arms.idle};
  command_.height_m = config_.start_height_m;
  p.pushes.start(physics_time_us_, p.rng);
}

World::~World() = default;

void World::set_command(const BalancerCommand& command) {
  // An arm action starts on a change of `arm` at a controller tick (200 Hz). A caller that sends an
  // action for one call and `none` on the next (fogbot-edge ticks at 200 Hz too, and a late tick is
  // followed by a quick one) could change it back before any controller tick saw it: the action
  // would be lost. So a new action is held until a controller tick has run with it.
  const bool hold = arm_unseen_ && command.arm == ArmAction::none;
  const ArmAction held = command_.arm;
  if (command.arm != ArmAction::none && command.arm != command_.arm) arm_unseen_ = true;
  command_ = command;
  if (hold) command_.arm = held;
}

void World::set_actuators(const ActuatorCommand& command) { actuators_ = command; }

void World::step(int64_t dt_us) {
  if (dt_us <= 0) return;
  time_us_ += dt_us;
  while (physics_time_us_ + kPhysicsStepUs <= time_us_) physics_step();
}

// One physics step, in this order: the controller (when its tick is due), the actuators, the pushes,
// the carrier's box, the contacts, the solver; then the encoders, the grasp aid and the box's support.
void World::physics_step() {
  Parts& p = *parts_;
  if (physics_time_us_ >= next_control_us_) {
    control_tick();
    next_control_us_ += static_cast<int64_t>(std::llround(config_.controller.period_s * 1e6));
  }
  drive_actuators(p.ode, actuators_);
  if (p.pushes.before_step(p.ode, physics_time_us_, p.rng)) ++counters_.pushes;
  if (p.carried) p.carried->before_step(p.ode, physics_time_us_, p.grasp.attach_time_us());
  const bool carried = p.carried && p.carried->holding();
  const ContactFlags contacts = p.contacts.collide(p.ode, config_.controller.model.arm_length_m, carried,
                                                   p.grasp.attached(), physics_time_us_);
  p.ode.solve(kPhysicsStepS);
  physics_time_us_ += kPhysicsStepUs;
  ++counters_.physics_steps;

  p.sensors->after_step(p.ode);
  if (p.ode.box != nullptr) {
    switch (p.grasp.update(p.ode, actuators_, contacts.hand_on_box, physics_time_us_)) {
      case GraspEvent::none: break;
      case GraspEvent::attached: ++counters_.attachments; break;
      case GraspEvent::detached: ++counters_.detachments; break;
    }
    p.support.update(contacts.box_on_support || carried, kPhysicsStepS);
  }
  if (contacts.chassis_on_floor) chassis_touched_floor_ = true;
}

void World::control_tick() {
  Parts& p = *parts_;
  const SensorReading reading =
      p.sensors->sample(p.ode, physics_time_us_, config_.controller.period_s, config_.imu, p.rng);
  ++counters_.control_ticks;
  if (!config_.internal_controller) return;
  actuators_ = controller_.update(reading, command_);
  arm_unseen_ = false;
  const ArmPhase phase = controller_.state().arm;
  if (!grasp_committed_ && (phase == ArmPhase::moving || phase == ArmPhase::closing)) {
    grasp_committed_ = true;
    if (p.carried) p.carried->on_grasp_committed();
  }
  if (phase == ArmPhase::idle) grasp_committed_ = false;
}

RobotState World::state() const { return controller_.state(); }

SensorReading World::sensors() const { return parts_->sensors->read(parts_->ode, physics_time_us_); }

GroundTruth World::truth() const {
  const Parts& p = *parts_;
  GroundTruth t;
  t.time_us = physics_time_us_;
  measure_robot(p.ode, config_.controller.model, t);
  measure_box(p.ode, t);
  if (t.box_present) {
    t.box_attached = p.grasp.attached();
    t.box_on_support = p.support.on_support();
    t.box_clear_of_support_s = p.support.clear_s();
    t.box_clear_max_s = p.support.clear_max_s();
    t.carrier_holding = p.carried && p.carried->holding();
    if (p.carried) t.carrier_box_target_m = p.carried->hands_position_m();
  }
  t.fallen = t.tilt_rad > 1.0 || chassis_touched_floor_;
  t.pushes = counters_.pushes;
  return t;
}

void World::push(const Eigen::Vector3d& impulse_ns) {
  if (parts_->pushes.push(impulse_ns, physics_time_us_)) ++counters_.pushes;
}

void World::set_floor_friction(double mu) {
  if (in_range(mu, fault_limits::kMinFloorFriction, fault_limits::kMaxFloorFriction)) {
    parts_->contacts.set_floor_friction(mu);
  }
}

void World::set_slope(double slope_rad) {
  if (in_range(slope_rad, -fault_limits::kMaxSlopeRad, fault_limits::kMaxSlopeRad)) {
    parts_->ode.set_gravity(gravity_on_slope(slope_rad));
  }
}

void World::add_box_mass(double mass_kg) {
  if (parts_->ode.box != nullptr && in_range(mass_kg, 0.0, fault_limits::kMaxAddedBoxMassKg)) {
    world_internal::add_box_mass(parts_->ode, mass_kg, config_.box_size_m);
  }
}

void World::set_imu_bias(const Eigen::Vector3d& accel_bias_mps2, const Eigen::Vector3d& gyro_bias_radps) {
  if (!accel_bias_mps2.allFinite() || !gyro_bias_radps.allFinite()) return;
  config_.imu.accel_bias_mps2 = accel_bias_mps2;
  config_.imu.gyro_bias_radps = gyro_bias_radps;
}

Pose3 World::camera_pose() const { return world_internal::camera_pose(parts_->ode, config_.controller.model); }

SceneView World::scene_view() const {
  return world_internal::scene_view(parts_->ode, config_, parts_->carried ? &*parts_->carried : nullptr);
}

bool World::camera_due() const { return renderer_ != nullptr && time_us_ >= next_frame_us_; }

CameraFrame World::render() {
  if (renderer_ == nullptr) return CameraFrame{};
  renderer_->set_camera_motion(world_internal::camera_motion(parts_->ode, config_.controller.model));
  CameraFrame frame = renderer_->capture(time_us_, camera_pose(), scene_view());
  ++counters_.frames_rendered;
  const auto period_us = static_cast<int64_t>(std::llround(1e6 / config_.camera_rate_hz));
  next_frame_us_ += period_us;
  if (next_frame_us_ <= time_us_) next_frame_us_ = time_us_ + period_us;
  return frame;
}

}  // namespace fogbot::sim
