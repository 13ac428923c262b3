#pragma once
// A robot's own camera and pickup geometry (its CameraInfo) turned into its pickup session's
// configuration: the controller gets the pinhole model of the robot's intrinsics (the server
// undistorts tag corners before the controller sees them), the robot's tag size, target size and
// tag id, the target point moved with the image centre, and the size tolerance scaled with the
// target so that it keeps its fraction. Everything else (gains, rates, time-outs) stays the server's.
// Pure.
#include "common/camera_model.hpp"
#include "server/pickup_session.hpp"

namespace fogbot::server {

/// `base` (the server's configuration, tuned to the simulated robot) for one robot's camera.
/// Throws std::invalid_argument naming the field when the result does not validate.
PickupSessionConfig config_for_camera(const PickupSessionConfig& base, const camera::RobotCamera& robot);

}  // namespace fogbot::server
