// Internal to World: what the camera renderer is given, from the ODE bodies: the phone camera's pose
// on the chassis, and the box, the table and the carrier (a person standing behind the box it holds).
#pragma once

#include "sim/camera/renderer.hpp"
#include "sim/robot_model.hpp"
#include "sim/scene_config.hpp"
#include "sim/world/carried_box.hpp"
#include "sim/world/ode_scene.hpp"

namespace fogbot::sim::world_internal {

/// world_from_camera of the phone camera (OpenCV optical frame), mounted at the model's camera_x_m,
/// camera_z_m on the chassis, looking along the chassis's +x.
Pose3 camera_pose(const OdeScene& scene, const RobotModel& model);

/// The phone camera's motion (linear and angular velocity in its optical frame), for motion blur.
CameraMotion camera_motion(const OdeScene& scene, const RobotModel& model);

/// The box (size and tag from config), the table top and the carrier's person, when present.
SceneView scene_view(const OdeScene& scene, const SceneConfig& config, const CarriedBox* carried);

}  // namespace fogbot::sim::world_internal
