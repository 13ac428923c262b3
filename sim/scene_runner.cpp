#include "sim/scene_runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <ostream>
#include <random>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sim/scene_geometry.hpp"
#include "sim/value_range.hpp"

namespace fogbot::sim {
namespace {

constexpr int64_t kTickUs = 5000;

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("SceneRunOptions: " + message);
}

}  // namespace

bool parse_scene_kind(const std::string& text, SceneKind& kind) {
  for (SceneKind k : {SceneKind::balance, SceneKind::push, SceneKind::pickup, SceneKind::carrier}) {
    if (text == to_string(k)) {
      kind = k;
      return true;
    }
  }
  return false;
}

const char* to_string(SceneKind kind) {
  switch (kind) {
    case SceneKind::balance: return "balance";
    case SceneKind::push: return "push";
    case SceneKind::pickup: return "pickup";
    case SceneKind::carrier: return "carrier";
  }
  return "?";
}

void SceneRunOptions::validate() const {
  require(in_range(duration_s, 0.001, 36000.0), "duration_s must be in (0, 36000]");
  require(in_range(push_ns, 0.0, 100.0), "push_ns must be in [0, 100]");
  require(in_range(push_interval_s, 0.2, 3600.0), "push_interval_s must be in [0.2, 3600]");
  require(in_range(slope_rad, -fault_limits::kMaxSlopeRad, fault_limits::kMaxSlopeRad),
          "slope_rad must be in [-0.35, 0.35]");
  require(in_range(floor_friction, fault_limits::kMinFloorFriction, fault_limits::kMaxFloorFriction),
          "floor_friction must be in [0.05, 5]");
  require(in_range(box_extra_mass_kg, 0.0, fault_limits::kMaxAddedBoxMassKg), "box_extra_mass_kg must be in [0, 10]");
}

SceneConfig make_scene_config(const SceneRunOptions& options) {
  options.validate();
  SceneConfig config;
  config.seed = options.seed;
  config.slope_rad = options.slope_rad;
  config.floor_friction = options.floor_friction;
  config.box_mass_kg = scene::kBoxMassKg + options.box_extra_mass_kg;
  config.camera = options.camera || !options.dump_frames_dir.empty();
  config.controller.law = options.law;
  switch (options.kind) {
    case SceneKind::balance:
      break;
    case SceneKind::push:
      config.pushes.enabled = true;
      config.pushes.impulse_ns = options.push_ns;
      config.pushes.min_interval_s = 0.75 * options.push_interval_s;
      config.pushes.max_interval_s = 1.25 * options.push_interval_s;
      break;
    case SceneKind::pickup:
      break;  // the default static scene: box on the table 2 m ahead
    case SceneKind::carrier: {
      // A person walks a seeded random path in front of the robot, then stops with the box at the
      // grasp spot in front of the robot and waits.
      config.box = BoxPlacement::carrier;
      CarrierConfig& c = config.carrier;
      c.hold_height_m = scene::kBoxCentreHeightM;
      c.random_path = false;
      std::mt19937_64 rng(options.seed);
      std::uniform_real_distribution<double> x(1.2, 2.5), y(-0.8, 0.8), v(0.3, 1.0);
      c.waypoint_count = 5;
      c.waypoints[0] = {2.5, 0.0};
      for (size_t i = 1; i + 1 < c.waypoint_count; ++i) c.waypoints[i] = {x(rng), y(rng)};
      c.waypoints[c.waypoint_count - 1] = {scene::kGraspStandoffM, 0.0};
      c.speed_mps = v(rng);
      c.dwell_s = 1.0;
      c.dodge_on_grasp = options.dodge;
      c.dodge_delay_s = 0.2;
      c.dodge_offset_m = {0.3, 0.5};  // a step back and aside while the arms reach
      break;
    }
  }
  return config;
}

std::string SceneReport::to_json() const {
  nlohmann::json j;
  j["scene"] = scene;
  j["seed"] = seed;
  j["balance_law"] = balance_law;
  j["simulated_s"] = simulated_s;
  j["wall_s"] = wall_s;
  j["real_time_factor"] = real_time_factor;
  j["fallen"] = fallen;
  j["max_tilt_rad"] = max_tilt_rad;
  j["pushes"] = pushes;
  j["final_pose"] = {{"x_m", final_x_m}, {"y_m", final_y_m}, {"yaw_rad", final_yaw_rad}};
  j["odometry"] = {{"x_m", odom_x_m}, {"y_m", odom_y_m}};
  j["grasp_attempted"] = grasp_attempted;
  j["box_attached"] = box_attached;
  j["box_clear_max_s"] = box_clear_max_s;
  j["pickup_succeeded"] = pickup_succeeded;
  j["grasps_failed"] = grasps_failed;
  j["frames"] = frames;
  j["frames_written"] = frames_written;
  j["final_arm_phase"] = final_arm_phase;
  return j.dump(2);
}

SceneReport run_scene(const SceneRunOptions& options, std::ostream& log) {
  const SceneConfig config = make_scene_config(options);
  World world(config);
  SceneReport report;
  report.scene = to_string(options.kind);
  report.balance_law = to_string(options.law);
  report.seed = options.seed;
  if (!options.dump_frames_dir.empty()) std::filesystem::create_directories(options.dump_frames_dir);

  const auto wall_start = std::chrono::steady_clock::now();
  const auto end_us = static_cast<int64_t>(options.duration_s * 1e6);
  BalancerCommand command;
  command.height_m = config.start_height_m;
  // Pickup: drive by odometry to the grasp spot, settle, grasp. Carrier: wait for the person, grasp.
  const double spot_x = config.box_position_m.x() - scene::kGraspStandoffM;
  enum class Script { drive, settle, grasp, done } script = Script::drive;
  int64_t settle_start_us = 0;
  uint64_t last_pushes = 0;
  bool last_fallen = false;
  ArmPhase last_phase = ArmPhase::idle;
  const int64_t carrier_wait_us = 1'000'000 * 14;
  for (int64_t t = 0; t < end_us; t += kTickUs) {
    const RobotState state = world.state();
    if (options.kind == SceneKind::pickup || options.kind == SceneKind::carrier) {
      switch (script) {
        case Script::drive:
          if (options.kind == SceneKind::pickup) {
            const double error = spot_x - state.odom_x_m;
            command.linear_mps = std::clamp(0.8 * error, -0.4, 0.4);
            if (std::abs(error) < 0.01 && std::abs(state.linear_mps) < 0.03) {
              script = Script::settle;
              settle_start_us = t;
            }
          } else if (t >= carrier_wait_us) {
            script = Script::settle;
            settle_start_us = t;
          }
          break;
        case Script::settle:
          command.linear_mps = 0.0;
          if (t - settle_start_us >= 1'000'000) {
            command.arm = ArmAction::grasp;
            report.grasp_attempted = true;
            script = Script::grasp;
            log << "t=" << static_cast<double>(t) * 1e-6 << " s: grasp at odom x "
                << state.odom_x_m << " m\n";
          }
          break;
        case Script::grasp:
        case Script::done:
          break;
      }
    }
    world.set_command(command);
    world.step(kTickUs);
    if (world.camera_due()) {
      CameraFrame frame = world.render();
      ++report.frames;
      if (!options.dump_frames_dir.empty()) {
        char name[64];
        std::snprintf(name, sizeof name, "/frame_%06llu.png",
                      static_cast<unsigned long long>(frame.sequence));
        if (write_png(frame.image, options.dump_frames_dir + name)) ++report.frames_written;
      }
    }
    const GroundTruth truth = world.truth();
    report.max_tilt_rad = std::max(report.max_tilt_rad, truth.tilt_rad);
    if (truth.pushes != last_pushes) {
      log << "t=" << static_cast<double>(t) * 1e-6 << " s: push " << truth.pushes << "\n";
      last_pushes = truth.pushes;
    }
    if (truth.fallen && !last_fallen) {
      log << "t=" << static_cast<double>(t) * 1e-6 << " s: FALLEN (tilt " << truth.tilt_rad << " rad)\n";
    }
    last_fallen = truth.fallen;
    const ArmPhase phase = world.state().arm;
    if (phase != last_phase) {
      log << "t=" << static_cast<double>(t) * 1e-6 << " s: arms " << to_string(phase) << "\n";
      last_phase = phase;
    }
  }
  const auto wall_end = std::chrono::steady_clock::now();
  const GroundTruth truth = world.truth();
  const RobotState state = world.state();
  report.simulated_s = static_cast<double>(world.time_us()) * 1e-6;
  report.wall_s = std::chrono::duration<double>(wall_end - wall_start).count();
  report.real_time_factor = report.wall_s > 0.0 ? report.simulated_s / report.wall_s : 0.0;
  report.fallen = truth.fallen;
  report.pushes = truth.pushes;
  report.final_x_m = truth.chassis_position_m.x();
  report.final_y_m = truth.chassis_position_m.y();
  report.final_yaw_rad = truth.yaw_rad;
  report.odom_x_m = state.odom_x_m;
  report.odom_y_m = state.odom_y_m;
  report.box_attached = truth.box_attached;
  report.box_clear_max_s = truth.box_clear_max_s;
  report.pickup_succeeded = report.grasp_attempted && truth.box_clear_max_s >= 2.0 && !truth.fallen;
  report.grasps_failed = world.controller().arms().counters().grasps_failed;
  report.final_arm_phase = to_string(state.arm);
  return report;
}

}  // namespace fogbot::sim
