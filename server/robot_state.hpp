#pragma once
// A robot's cloud-side state as one value: where its traffic goes (its session and its operators'),
// its pickup session (with the IBVS controller), and the search state its camera's ROI detection
// carries from frame to frame. Plain copyable data with no threads or sockets (the only pointers are
// the controller's reason texts, to static strings: see pickup_session.hpp), so that a robot can be
// handed to another server process: Relay::export_robot and ServerNode::export_robot produce it,
// adopt_robot continues from it exactly where the first owner was.
#include <cstdint>
#include <optional>
#include <vector>

#include "common/camera_model.hpp"
#include "server/pickup_session.hpp"
#include "server/sessions.hpp"
#include "server/vision/frame_pipeline.hpp"

namespace fogbot::server {

/// An operator bound to the robot: its session (address, clock sync for rewriting origin times) and
/// the origin_seq of its last mode request (copies of one request share it, and start one pickup).
struct OperatorRoute {
  Session session;
  std::uint64_t last_mode_seq = 0;
};

/// Where a robot's traffic goes.
struct RobotRoute {
  std::optional<Session> robot;  // nothing while the robot has no session
  std::vector<OperatorRoute> operators;
};

/// Everything the cloud keeps for one robot, to hand it to another owner.
struct RobotCloudState {
  std::uint32_t robot_id = 0;
  RobotRoute route;
  PickupSession pickup;
  /// The robot's camera model and pickup geometry from its CameraInfo (nothing until it sent one:
  /// the server's defaults, the simulated robot's, apply). The pickup session is configured for it.
  std::optional<camera::RobotCamera> camera;
  /// The detection worker's search state (the worker lives on its own thread; ServerNode fills this
  /// in, the Relay leaves it empty).
  vision::TrackingState roi;
};

}  // namespace fogbot::server
