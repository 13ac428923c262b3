#include "tests/sim/world_trace.hpp"

#include <array>
#include <cstdio>
#include <cstring>
#include <functional>
#include <stdexcept>

#include "sim/scene_geometry.hpp"
#include "sim/world.hpp"

namespace fogbot::sim::trace {
namespace {

/// FNV-1a over the bytes of the values fed to it (doubles bit for bit: -0.0 differs from 0.0).
class Fnv {
 public:
  void bytes(const void* data, size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < size; ++i) {
      hash_ ^= p[i];
      hash_ *= 1099511628211ULL;
    }
  }
  void add(double v) { bytes(&v, sizeof v); }
  void add(int64_t v) { bytes(&v, sizeof v); }
  void add(uint64_t v) { bytes(&v, sizeof v); }
  void add(int v) { bytes(&v, sizeof v); }
  void add(bool v) { add(static_cast<int>(v)); }
  void add(const Eigen::Vector3d& v) {
    for (int i = 0; i < 3; ++i) add(v[i]);
  }
  void add(const Eigen::Quaterniond& q) {
    for (int i = 0; i < 4; ++i) add(q.coeffs()[i]);
  }
  void add(const Eigen::Matrix3d& m) {
    for (int i = 0; i < 9; ++i) add(m.data()[i]);
  }
  void add(const Pose3& p) {
    add(p.rotation);
    add(p.translation_m);
  }
  uint64_t value() const { return hash_; }

 private:
  uint64_t hash_ = 14695981039346656037ULL;
};

void add_truth(Fnv& h, const GroundTruth& t) {
  h.add(t.time_us);
  h.add(t.chassis_position_m);
  h.add(t.chassis_orientation);
  for (double v : {t.yaw_rad, t.pitch_rad, t.roll_rad, t.tilt_rad, t.forward_speed_mps, t.yaw_rate_radps,
                   t.true_lean_rad, t.hip_to_axle_m}) {
    h.add(v);
  }
  h.add(t.box_position_m);
  h.add(t.box_orientation);
  for (bool v : {t.box_present, t.box_attached, t.box_on_support, t.carrier_holding, t.fallen}) h.add(v);
  h.add(t.box_clear_of_support_s);
  h.add(t.box_clear_max_s);
  h.add(t.carrier_box_target_m);
  h.add(t.pushes);
}

void add_state(Fnv& h, const RobotState& s) {
  h.add(s.time_us);
  for (double v : {s.linear_mps, s.yaw_rate_radps, s.height_m, s.lean_rad, s.pitch_rad, s.odom_x_m, s.odom_y_m,
                   s.odom_heading_rad}) {
    h.add(v);
  }
  h.add(s.fallen);
  h.add(static_cast<int>(s.arm));
  h.add(s.box_grasped);
}

void add_sensors(Fnv& h, const SensorReading& r, const WorldCounters& c) {
  h.add(r.time_us);
  h.add(r.joints.hip_rad);
  h.add(r.joints.knee_rad);
  for (const ArmAngles& a : r.joints.arms) {
    h.add(a.pitch_rad);
    h.add(a.yaw_rad);
  }
  for (size_t i = 0; i < 2; ++i) {
    h.add(r.wheel_angle_rad[i]);
    h.add(r.wheel_rate_radps[i]);
  }
  h.add(r.accel_mps2);
  h.add(r.gyro_radps);
  for (uint64_t v : {c.physics_steps, c.control_ticks, c.frames_rendered, c.attachments, c.detachments, c.pushes}) {
    h.add(v);
  }
}

void add_view(Fnv& h, const Pose3& camera, const SceneView& view) {
  h.add(camera);
  h.add(view.box.has_value());
  if (view.box) {
    h.add(view.box->world_from_box);
    h.add(view.box->size_m);
    h.add(view.box->tag_id);
    h.add(view.box->tag_size_m);
    h.add(view.box->albedo);
  }
  h.add(view.table.has_value());
  if (view.table) {
    h.add(view.table->world_from_table);
    h.add(view.table->size_m);
    h.add(view.table->top_thickness_m);
    h.add(view.table->leg_width_m);
  }
  h.add(view.person.has_value());
  if (view.person) {
    h.add(view.person->world_from_person);
    h.add(view.person->height_m);
    h.add(view.person->radius_m);
  }
}

void add_frame(Fnv& h, const CameraFrame& frame) {
  h.add(frame.capture_time_us);
  h.add(frame.sequence);
  h.add(frame.image.rows);
  h.add(frame.image.cols);
  h.add(frame.image.type());
  const size_t row_bytes = static_cast<size_t>(frame.image.cols) * frame.image.elemSize();
  for (int y = 0; y < frame.image.rows; ++y) h.bytes(frame.image.ptr(y), row_bytes);
}

/// The robot at the grasp spot in front of the box on its table (tests/sim/world_grasp_test.cpp).
void place_at_spot(SceneConfig& config, uint64_t seed) {
  config.seed = seed;
  config.robot_start = {config.box_position_m.x() - scene::kGraspStandoffM, 0.0, 0.0};
  config.pushes.enabled = true;
  config.pushes.impulse_ns = 1.0;
  config.pushes.min_interval_s = 1.0;
  config.pushes.max_interval_s = 2.0;
}

constexpr int64_t at(double seconds) { return static_cast<int64_t>(seconds * 1e6); }

/// The simulated time since the script's previous call: (from_us, to_us].
struct Window {
  int64_t from_us = -1;
  int64_t to_us = 0;
  /// True once, in the window holding `seconds`.
  bool due(double seconds) const { return from_us < at(seconds) && at(seconds) <= to_us; }
};

/// What a script does as time passes: change the command and call the fault injectors.
using Script = std::function<void(const Window& now, World& world, BalancerCommand& command)>;

struct Run {
  SceneConfig config;
  Script script;
};

// Filled in place: a SceneConfig holds unset carrier waypoints that a copy would read.
Run make_run(const std::string& scene, uint64_t seed) {
  Run run;
  SceneConfig& config = run.config;
  if (scene == "table") {
    place_at_spot(config, seed);
    run.script = [](const Window& t, World& world, BalancerCommand& command) {
      if (t.due(1.0)) command.arm = ArmAction::grasp;
      if (t.due(2.0)) world.set_floor_friction(0.8);
      if (t.due(3.0)) world.push({0.5, 0.2, 0.0});
      if (t.due(6.0)) world.add_box_mass(0.3);
      if (t.due(7.0)) world.set_imu_bias({0.05, 0.0, 0.0}, {0.0, 0.001, 0.0});
      if (t.due(8.0)) command.arm = ArmAction::release;
      if (t.due(11.0)) world.set_slope(0.03);
      if (t.due(12.0)) {
        command.linear_mps = -0.2;
        command.yaw_rate_radps = 0.3;
      }
      if (t.due(14.0)) command.arm = ArmAction::clap;
    };
    return run;
  }
  if (scene == "carrier" || scene == "dodge") {
    place_at_spot(config, seed);
    config.box = BoxPlacement::carrier;
    CarrierConfig& c = config.carrier;
    c.hold_height_m = scene::kBoxCentreHeightM;
    c.waypoint_count = 2;
    c.waypoints[0] = {2.6, 0.5};
    c.waypoints[1] = config.box_position_m;
    c.dwell_s = 0.5;
    if (scene == "dodge") {
      c.random_path = true;
      c.random_waypoints = 2;
      c.x_min_m = 1.8;
      c.x_max_m = 2.6;
      c.y_min_m = -0.4;
      c.y_max_m = 0.4;
      c.dodge_on_grasp = true;
      c.dodge_delay_s = 0.2;
      c.dodge_offset_m = {0.3, 0.5};
    }
    run.script = [](const Window& t, World&, BalancerCommand& command) {
      if (t.due(3.5)) command.arm = ArmAction::grasp;
      if (t.due(4.0)) command.arm = ArmAction::none;
    };
    return run;
  }
  if (scene == "floor") {
    config.seed = seed;
    config.box = BoxPlacement::floor;
    config.box_position_m = {1.0, 0.3};
    config.box_yaw_rad = 0.4;
    config.pushes.enabled = true;
    config.pushes.impulse_ns = 2.0;
    config.pushes.min_interval_s = 0.8;
    config.pushes.max_interval_s = 1.6;
    run.script = [](const Window& t, World& world, BalancerCommand& command) {
      if (t.due(0.0)) command.linear_mps = 0.3;
      if (t.due(1.0)) command.arm = ArmAction::disco;
      if (t.due(2.0)) world.set_slope(0.05);
      if (t.due(3.0)) {
        command.linear_mps = 0.0;
        command.yaw_rate_radps = 0.5;
      }
      if (t.due(5.0)) {
        command.yaw_rate_radps = 0.0;
        command.linear_mps = -0.2;
        command.height_m = 0.25;
      }
    };
    return run;
  }
  if (scene == "external") {
    config.seed = seed;
    config.box = BoxPlacement::none;
    config.internal_controller = false;
    run.script = [](const Window& t, World&, BalancerCommand& command) {
      if (t.due(1.0)) command.linear_mps = 0.2;
      if (t.due(2.0)) command.arm = ArmAction::clap;
      if (t.due(4.0)) command.yaw_rate_radps = -0.4;
    };
    return run;
  }
  throw std::invalid_argument("unknown trace scene '" + scene + "'");
}

}  // namespace

std::vector<std::string> scene_names() { return {"table", "carrier", "dodge", "floor", "external"}; }

TraceHashes run_trace(const std::string& scene, uint64_t seed, double seconds) {
  const Run run = make_run(scene, seed);
  World world(run.config);
  // The external scene's controller lives outside the world, as fogbot-sim --serve runs it.
  BalanceController outside(run.config.controller);
  BalancerCommand command;
  command.height_m = run.config.start_height_m;
  Fnv truth, state, sensors, views, frames;
  TraceHashes hashes;
  hashes.scene = scene;
  // Uneven steps exercise the carried remainders; the pattern is 5 ms on average.
  constexpr std::array<int64_t, 6> kStepsUs = {5000, 5000, 2500, 7500, 4000, 6000};
  const int64_t end_us = at(seconds);
  Window window;
  for (size_t i = 0; world.time_us() < end_us; ++i) {
    window.to_us = world.time_us();
    run.script(window, world, command);
    window.from_us = window.to_us;
    if (run.config.internal_controller) {
      world.set_command(command);
    } else {
      world.set_actuators(outside.update(world.sensors(), command));
    }
    world.step(kStepsUs[i % kStepsUs.size()]);
    ++hashes.steps;
    add_truth(truth, world.truth());
    add_state(state, run.config.internal_controller ? world.state() : outside.state());
    add_sensors(sensors, world.sensors(), world.counters());
    if (world.camera_due()) {
      add_view(views, world.camera_pose(), world.scene_view());
      add_frame(frames, world.render());
    }
  }
  hashes.truth = truth.value();
  hashes.state = state.value();
  hashes.sensors = sensors.value();
  hashes.views = views.value();
  hashes.frames = frames.value();
  hashes.frames_rendered = world.counters().frames_rendered;
  hashes.attachments = world.counters().attachments;
  hashes.pushes = world.counters().pushes;
  return hashes;
}

std::string to_string(const TraceHashes& h) {
  char line[256];
  std::snprintf(line, sizeof line,
                "%-8s truth %016llx state %016llx sensors %016llx views %016llx frames %016llx "
                "steps %llu frames %llu attachments %llu pushes %llu",
                h.scene.c_str(), static_cast<unsigned long long>(h.truth), static_cast<unsigned long long>(h.state),
                static_cast<unsigned long long>(h.sensors), static_cast<unsigned long long>(h.views),
                static_cast<unsigned long long>(h.frames), static_cast<unsigned long long>(h.steps),
                static_cast<unsigned long long>(h.frames_rendered), static_cast<unsigned long long>(h.attachments),
                static_cast<unsigned long long>(h.pushes));
  return line;
}

}  // namespace fogbot::sim::trace
