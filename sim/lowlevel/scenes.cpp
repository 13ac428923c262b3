#include "sim/lowlevel/scenes.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "sim/scene_geometry.hpp"

namespace fogbot::sim {

SceneConfig make_scene(const std::string& name, std::uint64_t seed) {
  SceneConfig config;
  config.seed = seed == 0 ? 1 : seed;
  std::mt19937_64 rng(seed);
  auto uniform = [&](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  if (name == "static") {
    // The paper's static pickup: the robot about 2 m from the box, within 20 degrees of the tag's
    // normal, roughly facing it. Seed 0 is the nominal pose: 2 m straight ahead.
    config.box = BoxPlacement::table;
    config.box_position_m = {scene::kBoxStartXM, 0.0};
    if (seed != 0) {
      const double distance = uniform(1.7, 2.3);
      const double bearing = uniform(-20.0, 20.0) * M_PI / 180.0;  // off the tag's normal
      const double x = scene::kBoxStartXM - distance * std::cos(bearing);
      const double y = -distance * std::sin(bearing);
      const double facing = std::atan2(0.0 - y, scene::kBoxStartXM - x);
      config.robot_start = Pose2{x, y, facing + uniform(-10.0, 10.0) * M_PI / 180.0};
    }
  } else if (name == "turned") {
    // The static pickup with the tag out of the camera's view at the start: the robot about 2 m from
    // the box, turned 90 to 180 degrees away from it, to either side (the camera sees +-28 degrees).
    // Seed 0: 2 m straight ahead, turned 135 degrees to the right (a left turn of 225 degrees, or a
    // right one of 135, brings it back).
    config.box = BoxPlacement::table;
    config.box_position_m = {scene::kBoxStartXM, 0.0};
    const double distance = seed == 0 ? 2.0 : uniform(1.7, 2.3);
    const double bearing = seed == 0 ? 0.0 : uniform(-20.0, 20.0) * M_PI / 180.0;
    const double away = seed == 0 ? -135.0 : (uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0) * uniform(90.0, 180.0);
    const double x = scene::kBoxStartXM - distance * std::cos(bearing);
    const double y = -distance * std::sin(bearing);
    const double facing = std::atan2(0.0 - y, scene::kBoxStartXM - x);
    config.robot_start = Pose2{x, y, facing + away * M_PI / 180.0};
  } else if (name == "carrier") {
    // A person carrying the box, starting up to 6 m away, walking a seeded random path.
    config.box = BoxPlacement::carrier;
    const double start_x = seed == 0 ? 3.0 : uniform(2.0, 6.0);
    const double start_y = seed == 0 ? 0.0 : uniform(-0.3, 0.3) * start_x;
    config.carrier.waypoints[0] = {start_x, start_y};
    config.carrier.random_path = true;
    config.carrier.random_waypoints = 3;
    config.carrier.x_min_m = 1.5;
    config.carrier.x_max_m = 4.0;
    config.carrier.y_min_m = -0.8;
    config.carrier.y_max_m = 0.8;
    config.carrier.speed_min_mps = 0.2;
    config.carrier.speed_max_mps = 0.5;
    config.carrier.dwell_s = 3.0;
    config.carrier.hold_height_m = scene::kBoxCentreHeightM;
    config.robot_start = Pose2{0.0, 0.0, std::atan2(start_y, start_x)};
  } else if (name == "empty") {
    config.box = BoxPlacement::none;
  } else {
    throw std::invalid_argument("unknown scene '" + name + "' (static, turned, carrier or empty)");
  }
  return config;
}

void use_camera_preset(SceneConfig& scene, CameraPreset preset) {
  scene.camera_config = with_camera_preset(scene.camera_config, preset, scene.tag_id);
  scene.camera_config.realism.frame_period_s = 1.0 / scene.camera_rate_hz;
}

}  // namespace fogbot::sim
