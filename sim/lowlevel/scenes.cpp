#include "sim/lowlevel/scenes.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

#include "sim/scene_geometry.hpp"

namespace fogbot::sim {

Pose2 anywhere_start(const Eigen::Vector2d& box_position_m, const StartDraw& draw) {
  const double off_normal = draw.off_normal_deg * M_PI / 180.0;
  const double tag_x = box_position_m.x() - scene::kBoxSizeM / 2.0;  // the tag face looks along -x
  const double x = tag_x - draw.distance_m * std::cos(off_normal);
  const double y = box_position_m.y() - draw.distance_m * std::sin(off_normal);
  const double facing = std::atan2(box_position_m.y() - y, tag_x - x);
  return Pose2{x, y, facing + draw.bearing_deg * M_PI / 180.0};
}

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
  } else if (name == "anywhere") {
    // Wherever teleoperation may leave the robot: 0.6 to 5 m from the tag (wheel midpoint to the tag's
    // centre, on the floor), up to 50 degrees off the tag's normal, heading anywhere in a full turn
    // relative to the tag. Seed 0: 2 m straight ahead, facing it.
    config.box = BoxPlacement::table;
    config.box_position_m = {scene::kBoxStartXM, 0.0};
    const StartDraw draw = seed == 0 ? StartDraw{2.0, 0.0, 0.0}
                                     : StartDraw{uniform(0.6, 5.0), uniform(-50.0, 50.0), uniform(-180.0, 180.0)};
    config.robot_start = anywhere_start(config.box_position_m, draw);
  } else if (name == "two_boxes") {
    // Two tagged boxes in view, each on its own table: the one that can be lifted (tag 0) 2.2 m ahead
    // and 0.35 m to the right, and a fixed one (tag 1, FixedBoxConfig) nearer, 1.6 m ahead and 0.55 m
    // to the left. From the start its tag is the larger in the image (1.55 m away against 2.08 m), so
    // `pickup start` (the largest in view) takes it and `pickup start 0` must ignore it. Seed 0: the
    // robot at the origin facing +x; other seeds move it up to 0.1 m and turn it up to 5 degrees.
    config.box = BoxPlacement::table;
    config.box_position_m = {2.2, -0.35};
    config.second_box = FixedBoxConfig{{1.6, 0.55}, 0.0, 1};
    if (seed != 0) {
      config.robot_start = Pose2{uniform(-0.1, 0.1), uniform(-0.1, 0.1), uniform(-5.0, 5.0) * M_PI / 180.0};
    }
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
    throw std::invalid_argument("unknown scene '" + name + "' (static, turned, anywhere, two_boxes, carrier or empty)");
  }
  return config;
}

void use_camera_preset(SceneConfig& scene, CameraPreset preset) {
  scene.camera_config = with_camera_preset(scene.camera_config, preset, scene.tag_id);
  scene.camera_config.realism.frame_period_s = 1.0 / scene.camera_rate_hz;
}

}  // namespace fogbot::sim
