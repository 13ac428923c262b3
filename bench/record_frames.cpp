// fogbot-record-frames: records a camera stream once for the emulated robots of the fleet benches
// (sim/emulator/frame_recording.hpp, docs/fleet.md "Recorded frames"). The simulated camera
// (sim::CameraRenderer through the vision tests' scene: 640x480, f 600 px, sensor noise 2) renders a
// box carrying tag 7 (0.16 m) along the vision tests' approach, from 6 m to 0.5 m with sway and yaw,
// each frame JPEG-encoded as the edge encodes it; the file holds them with the camera's CameraInfo.
//
//   fogbot-record-frames --out FILE [--frames 30] [--quality 80] [--rate-hz 15]
// Prints one JSON line (frames, bytes, mean frame size) on success; exit 2 for a bad flag.
#include <iostream>
#include <numeric>

#include <nlohmann/json.hpp>

#include "common/cli.hpp"
#include "sim/emulator/frame_recording.hpp"
#include "tests/server/vision/vision_scene.hpp"

int main(int argc, char** argv) {
  using namespace fogbot;
  cli::Program program("fogbot-record-frames",
                       "Renders a camera stream of an approach to a tagged box with the simulated camera and "
                       "records it (JPEG frames and the CameraInfo) for the emulated robots of the fleet benches.");
  std::string out;
  int frames = 30, quality = 80;
  double rate_hz = 15;
  program.app.add_option("--out", out, "the recording to write")->required();
  program.app.add_option("--frames", frames, "frames along the approach")->check(CLI::Range(2, 4096));
  program.app.add_option("--quality", quality, "JPEG quality")->check(CLI::Range(10, 100));
  program.app.add_option("--rate-hz", rate_hz, "the rate the stream is recorded at")->check(CLI::Range(1.0, 120.0));
  if (const auto status = program.parse(argc, argv)) return *status;

  server::vision::testing::Scene scene;
  sim::FrameRecording rec;
  rec.width_px = static_cast<std::uint16_t>(scene.config().intrinsics.width_px);
  rec.height_px = static_cast<std::uint16_t>(scene.config().intrinsics.height_px);
  rec.frame_period_us = static_cast<std::uint32_t>(1e6 / rate_hz);
  rec.camera_info.camera.model = scene.config().intrinsics;
  rec.camera_info.camera.pickup.box_tag_id = server::vision::testing::TagPlacement{}.tag_id;
  rec.camera_info.camera.pickup.tag_size_m = server::vision::testing::TagPlacement{}.tag_size_m;
  rec.camera_info.revision = 1;
  std::uint32_t offset_us = 0;
  for (const auto& placement : server::vision::testing::approach_sequence(frames)) {
    rec.frames.push_back({offset_us, server::vision::testing::encode_jpeg(scene.render(placement).gray, quality)});
    offset_us += rec.frame_period_us;
  }
  try {
    sim::save_recording(out, rec);
    // Read back as a player reads it: the file on disk is what the benches get.
    const sim::FrameRecording back = sim::load_recording(out);
    const std::size_t bytes = std::accumulate(back.frames.begin(), back.frames.end(), std::size_t{0},
                                              [](std::size_t n, const sim::RecordedFrame& f) { return n + f.jpeg.size(); });
    std::cout << nlohmann::json{{"recording", out},
                                {"frames", back.frames.size()},
                                {"jpeg_bytes", bytes},
                                {"mean_frame_bytes", bytes / back.frames.size()},
                                {"camera", camera::describe(back.camera_info.camera)}}
                     .dump()
              << "\n";
  } catch (const std::exception& e) {
    std::cerr << "fogbot-record-frames: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
