// A real robot's camera, end to end without a device: fogbot-edge streams a recorded image sequence
// through --camera (the same VideoCapture path as a V4L2 device) with its calibration file to the
// real fogbot-server, which detects the tag in it. The frames are rendered here through a webcam's
// lens; the server's detections (what operators get: the image's corners) must be those of the same
// frames fed to the pipeline in-process, the server must hold the robot's camera, and the end of the
// sequence must be reported without stopping the edge.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "common/camera_model_file.hpp"
#include "server/vision/frame_pipeline.hpp"
#include "sim/camera/camera_realism.hpp"
#include "sim/camera/renderer.hpp"
#include "tests/system/system_support.hpp"

namespace fogbot::systest {
namespace {

constexpr int kFrames = 40;
constexpr int kTagId = 3;

sim::CameraConfig webcam() {
  sim::CameraConfig config = sim::with_camera_effect(sim::CameraConfig{}, sim::CameraEffect::distortion);
  config.seed = 5;
  return config;
}

// Frame i: the tag 1.8 m ahead, swaying 0.3 m sideways over the sequence.
cv::Mat render(sim::CameraRenderer& renderer, int i) {
  sim::Pose3 camera;
  camera.rotation = sim::forward_left_up_from_optical();
  camera.translation_m = Eigen::Vector3d(0, 0, 0.5);
  sim::SceneView scene;
  sim::BoxView box;
  box.tag_id = kTagId;
  box.world_from_box.translation_m = Eigen::Vector3d(1.95, 0.3 * std::sin(0.15 * i), 0.5);
  scene.box = box;
  return renderer.render(camera, scene);
}

double corner_distance_px(const protocol::TagObservation& a, const server::vision::TagDetection& b) {
  double worst = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    worst = std::max(worst, static_cast<double>(std::hypot(a.corners_px[2 * k] - b.corners_px[k].x,
                                                            a.corners_px[2 * k + 1] - b.corners_px[k].y)));
  }
  return worst;
}

TEST(EdgeCameraSystem, ARecordedSequenceStreamedThroughCameraIsDetectedByTheServerAsInProcess) {
  System sys("edge-camera");
  const sim::CameraConfig config = webcam();
  sim::CameraRenderer renderer(config);
  fs::create_directories(sys.keys.dir / "frames");
  // What the server will see: the edge reads each PNG, makes it grey (it is), encodes it at the
  // JPEG quality below; the pipeline here decodes the same bytes.
  std::vector<std::vector<server::vision::TagDetection>> in_process;
  server::vision::FramePipeline pipeline(server::vision::DetectorConfig{});
  for (int i = 0; i < kFrames; ++i) {
    const cv::Mat grey = render(renderer, i);
    char name[32];
    std::snprintf(name, sizeof name, "%03d.png", i);
    ASSERT_TRUE(cv::imwrite((sys.keys.dir / "frames" / name).string(), grey));
    std::vector<std::uint8_t> jpeg;
    cv::imencode(".jpg", grey, jpeg, {cv::IMWRITE_JPEG_QUALITY, 60});
    const auto result = pipeline.process(static_cast<std::uint32_t>(i), 0, jpeg);
    ASSERT_TRUE(result.has_value());
    in_process.push_back(result->tags);
  }
  ASSERT_TRUE(camera::write_camera_model_file(sys.keys.path("camera.json"), config.intrinsics, {0.1, 16, "rendered"}));

  sys.start_server();
  TestOperator op(sys.keys.op, sys.server_addr, 100);
  ASSERT_TRUE(op.run_until([&] { return op.accepted(); }, 10s)) << sys.logs();
  sys.start_edge("empty", {"--camera", sys.keys.path("frames/%03d.png"), "--camera-rate-hz", "10",
                           "--camera-jpeg-quality", "60", "--camera-model", sys.keys.path("camera.json"),
                           "--box-tag-id", std::to_string(kTagId)});
  // 40 frames at 10 Hz: 4 s, then telemetry says the camera stopped.
  const bool ended = op.run_until([&] { return op.telemetry() && op.telemetry()->camera_stopped; }, 30s);
  op.run_for(1s);  // the last detections
  const auto edge = sys.stop_edge();
  const auto server = sys.stop_server();
  ASSERT_TRUE(ended) << "the edge never reported the sequence's end\n" << sys.logs();

  // Every detection the server sent is one of the in-process detections of these frames: the same
  // id, corners within 0.5 px (the server's tracker may have searched a frame at another decimation).
  int matched = 0;
  for (const protocol::Detections& d : op.detection_log()) {
    for (std::size_t t = 0; t < d.count; ++t) {
      const protocol::TagObservation& tag = d.tags[t];
      EXPECT_EQ(tag.id, kTagId);
      double best = 1e9;
      for (const auto& frame : in_process) {
        for (const auto& mine : frame) {
          if (mine.id == tag.id) best = std::min(best, corner_distance_px(tag, mine));
        }
      }
      EXPECT_LT(best, 0.5) << "frame " << d.frame_id;
      matched += best < 0.5 ? 1 : 0;
    }
  }
  // Frames before the server's detection worker started and frames a busy worker dropped are not
  // detected; most are.
  EXPECT_GE(matched, kFrames / 2) << sys.logs();

  ASSERT_TRUE(edge.is_object()) << sys.logs();
  EXPECT_EQ(edge["camera"]["stopped"], true);
  EXPECT_EQ(edge["camera"]["why_stopped"], "the file or sequence ended");
  EXPECT_EQ(edge["camera"]["frames_read"], kFrames);
  EXPECT_EQ(edge["camera_info"]["acknowledged"], true) << edge.dump(2);
  EXPECT_FALSE(edge["fell"].get<bool>());
  ASSERT_TRUE(server.is_object());
  EXPECT_GE(server["vision"]["camera_infos"].get<int>(), 1);
  const std::string held = server["vision"]["robot_cameras"]["100"].get<std::string>();
  EXPECT_NE(held.find("k1 -0.2"), std::string::npos) << held;
  EXPECT_NE(held.find("tag 3"), std::string::npos) << held;
}

}  // namespace
}  // namespace fogbot::systest
