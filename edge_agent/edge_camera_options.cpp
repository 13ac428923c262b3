#include "edge_agent/edge_camera_options.hpp"

#include <cstdio>
#include <stdexcept>

#include "common/camera_model_file.hpp"
#include "sim/lowlevel/scenes.hpp"

namespace fogbot::edge {

void add_camera_options(CLI::App& app, EdgeCameraOptions& o) {
  app.add_option("--camera", o.source,
                 "frames from a real camera instead of the balancer's: a V4L2 device (/dev/video0 or 0), a video "
                 "file, or an image sequence (frames/%04d.png); a missing device exits 2");
  app.add_option("--camera-stream", o.stream,
                 "on (default): the camera's frames go to the server; off: no frames (the simulated camera renders "
                 "nothing; for measuring what the stream costs the commands)")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--camera-size", o.size, "with --camera: WxH asked of the device, frames resized to it (default: its own)");
  app.add_option("--camera-rate-hz", o.rate_hz,
                 "with --camera: a device's frame rate (0: its own), the pace of a file or sequence (0: 15 Hz)")
      ->check(CLI::Range(0.0, 240.0));
  app.add_option("--camera-jpeg-quality", o.jpeg_quality, "with --camera: JPEG quality of the uplink, 10..100")
      ->check(CLI::Range(10, 100));
  app.add_option("--camera-latency-ms", o.latency_ms,
                 "with --camera: light to read, subtracted from the read time when the backend gives no buffer time")
      ->check(CLI::Range(0.0, 1000.0));
  app.add_option("--camera-model", o.model_path,
                 "the camera's intrinsics and distortion (a fogbot-calibrate file) told to the server (default: the "
                 "simulated phone camera's)");
  app.add_option("--camera-realism", o.realism,
                 "with the simulated camera: clean (the default) or real (noise, motion blur, lighting and auto "
                 "exposure, lens distortion, tag-like clutter: docs/camera.md)")
      ->check(CLI::IsMember({"clean", "real"}));
  app.add_option("--box-tag-id", o.box_tag_id,
                 "the tag36h11 id on the box, -1: none (the operator names one, else the largest in view; "
                 "default: the simulated scene's tag with --balancer sim and one box, else -1)")
      ->check(CLI::Range(-2, 586));
  app.add_option("--tag-size-m", o.tag_size_m, "the box tag's black square, metres")->check(CLI::Range(0.01, 2.0));
  app.add_option("--grasp-distance-m", o.grasp_distance_m,
                 "camera to tag at the grasp spot, metres: the target size is fx * tag / distance")
      ->check(CLI::Range(0.1, 5.0));
  app.add_option("--grasp-height-m", o.grasp_height_m,
                 "the body height (hip to axle) of the grasp, metres (default: the simulated robot's, 0.339)")
      ->check(CLI::Range(0.0, 3.0));
}

EdgeCameraSetup build_camera_setup(const EdgeCameraOptions& o, SimBalancerConfig* sim) {
  EdgeCameraSetup setup;
  const auto preset = sim::parse_camera_preset(o.realism);
  if (!preset) throw std::invalid_argument("--camera-realism: clean or real");
  if (*preset != sim::CameraPreset::clean && (sim == nullptr || !o.source.empty())) {
    throw std::invalid_argument("--camera-realism real needs the simulated camera (--balancer sim, no --camera)");
  }
  if (sim != nullptr) sim::use_camera_preset(sim->scene, *preset);
  if (sim != nullptr && !o.source.empty()) sim->scene.camera = false;  // the real camera's frames replace it
  if (o.stream == "off") {
    if (!o.source.empty()) throw std::invalid_argument("--camera-stream off and --camera: give one of them");
    if (sim != nullptr) sim->scene.camera = false;
  }

  camera::RobotCamera& c = setup.camera;
  if (!o.model_path.empty()) {
    c.model = camera::read_camera_model_file(o.model_path);  // names the file and the field
  } else if (sim != nullptr && o.source.empty()) {
    c.model = sim->scene.camera_config.intrinsics;  // the frames are the simulated camera's
  }
  // A scene of several boxes has no one box: the operator names the tag, or the server takes the
  // largest in view.
  const bool one_box = sim != nullptr && !sim->scene.second_box;
  c.pickup.box_tag_id = o.box_tag_id >= -1 ? o.box_tag_id : (one_box ? sim->scene.tag_id : -1);
  c.pickup.tag_size_m = o.tag_size_m;
  c.pickup.target_size_px = c.model.fx_px * o.tag_size_m / o.grasp_distance_m;
  if (o.grasp_height_m >= 0) {
    c.pickup.grasp_height_m = o.grasp_height_m;
  } else if (sim != nullptr) {
    c.pickup.grasp_height_m = sim->scene.start_height_m;
  }
  if (const char* why = c.problem()) throw std::invalid_argument(std::string("--camera-model/--tag-size-m/--grasp-*: ") + why);

  if (!o.source.empty()) {
    CameraCaptureConfig capture;
    capture.source = o.source;
    if (!o.size.empty()) {
      char x = 0;
      char rest = 0;
      if (std::sscanf(o.size.c_str(), "%d%c%d%c", &capture.width_px, &x, &capture.height_px, &rest) != 3 || x != 'x') {
        throw std::invalid_argument("--camera-size: WxH, e.g. 640x480, not '" + o.size + "'");
      }
    }
    capture.rate_hz = o.rate_hz;
    capture.jpeg_quality = o.jpeg_quality;
    capture.latency_us = static_cast<std::int64_t>(o.latency_ms * 1000.0);
    try {
      capture.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(std::string("--camera: ") + e.what());
    }
    if (capture.width_px > 0) check_frame_size(c.model, capture.width_px, capture.height_px);
    setup.capture = capture;
  }
  return setup;
}

void check_frame_size(const camera::CameraModel& model, int width_px, int height_px) {
  if (width_px != model.width_px || height_px != model.height_px) {
    throw std::invalid_argument("--camera: frames are " + std::to_string(width_px) + "x" + std::to_string(height_px) +
                                " but the camera model is " + std::to_string(model.width_px) + "x" +
                                std::to_string(model.height_px) + " (give --camera-model, or --camera-size)");
  }
}

}  // namespace fogbot::edge
