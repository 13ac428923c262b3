#pragma once
// fogbot-edge's camera flags in one block: where the frames come from (the simulated camera, with a
// realism preset, or a real camera through --camera), the camera model the server is told (a
// calibration file, else the simulated camera's), and the pickup geometry of the robot's box.
#include <cstdint>
#include <optional>
#include <string>

#include "common/cli.hpp"
#include "common/camera_model.hpp"
#include "edge_agent/camera_capture.hpp"
#include "edge_agent/sim_balancer.hpp"

namespace fogbot::edge {

/// The camera flags as given.
struct EdgeCameraOptions {
  std::string source;               // --camera
  std::string stream = "on";        // --camera-stream: off sends no frames at all
  std::string size;                 // --camera-size WxH
  double rate_hz = 0;               // --camera-rate-hz
  int jpeg_quality = 60;            // --camera-jpeg-quality
  double latency_ms = 30;           // --camera-latency-ms
  std::string model_path;           // --camera-model
  std::string realism = "clean";    // --camera-realism
  int box_tag_id = -2;              // --box-tag-id; -2: the default (the scene's tag, else any)
  double tag_size_m = 0.16;         // --tag-size-m
  double grasp_distance_m = 0.45;   // --grasp-distance-m
  double grasp_height_m = -1;       // --grasp-height-m; < 0: the default
};

/// Adds the camera flags to `app`.
void add_camera_options(CLI::App& app, EdgeCameraOptions& options);

/// What the camera flags mean for a run.
struct EdgeCameraSetup {
  std::optional<CameraCaptureConfig> capture;  // --camera: frames from it instead of the balancer
  camera::RobotCamera camera;                  // what the server is told
};

/// Builds the setup. `sim`: the simulated backend's configuration (nullptr for another balancer),
/// whose camera takes the realism preset and whose camera model and scene are the defaults. Throws
/// std::invalid_argument naming the flag (a bad size, an unreadable or invalid model file, a preset
/// without the simulated camera, a geometry the server would refuse).
EdgeCameraSetup build_camera_setup(const EdgeCameraOptions& options, SimBalancerConfig* sim);

/// Refuses (std::invalid_argument) frames of another size than the model's: the server would
/// undistort them with the wrong intrinsics.
void check_frame_size(const camera::CameraModel& model, int width_px, int height_px);

}  // namespace fogbot::edge
