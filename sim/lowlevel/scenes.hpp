#pragma once
// The scenes of the whole-system runs (quick start, system tests, soak): the paper's static pickup with
// seeded start poses (facing the box, or turned away from it), the walking carrier, and an empty floor. Shared by fogbot-edge's in-process
// simulation and `fogbot-sim --serve`.
#include <cstdint>
#include <string>

#include "sim/world.hpp"

namespace fogbot::sim {

/// "static": the box on its table 2 m ahead; seed 0 is that nominal pose, other seeds start the robot
/// 1.7 to 2.3 m away, up to 20 degrees off the tag's normal, facing the box within 10 degrees.
/// "turned": as static, but the robot turned 90 to 180 degrees away from the box (either side; seed
/// 0: 2 m straight ahead, turned 135 degrees right), so the tag is out of the camera's view.
/// "anywhere": the box on its table, the robot 0.6 to 5 m from the tag, up to 50 degrees off its
/// normal, heading anywhere in a full turn (anywhere_start; seed 0: 2 m ahead, facing it).
/// "two_boxes": the box (tag 0) on its table 2.2 m ahead and 0.35 m right, and a fixed second box
/// (tag 1) on its own table nearer, 1.6 m ahead and 0.55 m left, larger in the image at the start.
/// "carrier": a person holding the box 2 to 6 m away walks a seeded random path.
/// "empty": no box, no table. Throws std::invalid_argument for another name.
SceneConfig make_scene(const std::string& name, std::uint64_t seed);

/// A start pose of the "anywhere" scene: distance from the tag's centre (on the floor), the angle of
/// that line off the tag's normal, and the robot's heading off the direction to the tag (positive:
/// turned left, counter-clockwise).
struct StartDraw {
  double distance_m = 2.0;
  double off_normal_deg = 0.0;
  double bearing_deg = 0.0;
};
/// The robot's pose for `draw` with the box (its tag facing -x) at box_position_m.
Pose2 anywhere_start(const Eigen::Vector2d& box_position_m, const StartDraw& draw);

/// The scene's camera with a preset's effects (camera_realism.hpp), seeded by the scene's seed (World
/// seeds its renderer), the box's tag kept out of the distractors, the light steps timed by the
/// scene's camera rate.
void use_camera_preset(SceneConfig& scene, CameraPreset preset);

}  // namespace fogbot::sim
