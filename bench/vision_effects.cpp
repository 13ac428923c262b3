#include "bench/vision_effects.hpp"

#include <chrono>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/imgcodecs.hpp>

#include "common/percentiles.hpp"
#include "server/vision/corner_undistortion.hpp"
#include "server/vision/frame_pipeline.hpp"
#include "server/vision/tag_detector.hpp"
#include "sim/camera/camera_realism.hpp"
#include "tests/server/vision/vision_scene.hpp"

namespace fogbot::bench {
namespace {

using server::vision::DetectorConfig;
using server::vision::TagDetection;
namespace testing = server::vision::testing;
using Clock = std::chrono::steady_clock;

constexpr double kCorrectCornerErrorPx = 2.0;
constexpr std::int64_t kFramePeriodUs = 66'667;  // 15 Hz
constexpr int kBoxTagId = 7;

struct Condition {
  std::string name;
  sim::CameraConfig camera;
};

std::vector<Condition> conditions() {
  std::vector<Condition> out{{"clean", sim::CameraConfig{}}};
  for (const sim::CameraEffect effect : sim::kAllCameraEffects) {
    sim::CameraConfig c = sim::with_camera_effect(sim::CameraConfig{}, effect);
    c.realism.exclude_tag_id = kBoxTagId;
    out.push_back({sim::to_string(effect), c});
  }
  out.push_back({"all", sim::with_camera_preset(sim::CameraConfig{}, sim::CameraPreset::realistic, kBoxTagId)});
  return out;
}

// A balancing robot's own motion while it approaches: forward at 0.4 m/s, its lean rocking the camera
// at up to 0.3 rad/s (0.7 Hz) and its heading corrections turning it at up to 0.6 rad/s (0.25 Hz).
sim::CameraMotion robot_motion(std::size_t frame) {
  const double t = static_cast<double>(frame) * kFramePeriodUs * 1e-6;
  sim::CameraMotion m;
  m.linear_mps = Eigen::Vector3d(0.0, 0.0, 0.4);
  m.angular_radps = Eigen::Vector3d(0.3 * std::sin(2.0 * std::numbers::pi * 0.7 * t),
                                    -0.6 * std::sin(2.0 * std::numbers::pi * 0.25 * t + 1.0), 0.0);
  return m;
}

struct Score {
  std::vector<double> detect_ms, corner_error_px, repeat_recall;
  int correct = 0, attempts = 0, other_ids = 0;
  void add(const std::vector<TagDetection>& tags, const testing::RenderedTag& truth) {
    ++attempts;
    for (const auto& tag : tags) {
      if (tag.id != kBoxTagId) {
        ++other_ids;
        continue;
      }
      const double error = testing::median_corner_error_px(tag.undistorted.corners_px, truth.truth_px);
      if (error > kCorrectCornerErrorPx) continue;
      ++correct;
      corner_error_px.push_back(error);
    }
  }
  nlohmann::json json() const {
    return {{"recall", attempts > 0 ? static_cast<double>(correct) / attempts : 0.0},
            {"recall_repeat_min", stats::percentile(repeat_recall, 0.0)},
            {"recall_repeat_max", stats::percentile(repeat_recall, 1.0)},
            {"corner_error_px_median", stats::percentile(corner_error_px, 0.5)},
            {"corner_error_px_p90", stats::percentile(corner_error_px, 0.9)},
            {"detect_ms_median", stats::percentile(detect_ms, 0.5)},
            {"detect_ms_p90", stats::percentile(detect_ms, 0.9)},
            {"other_tag_ids_per_frame", attempts > 0 ? static_cast<double>(other_ids) / attempts : 0.0},
            {"frames", attempts}};
  }
};

}  // namespace

nlohmann::json measure_camera_effects(const EffectsOptions& options) {
  nlohmann::json out;
  out["truth"] = "corner error against the renderer's pinhole projection (undistorted pixels); correct if its id "
                 "is the box's and the median corner error is below 2 px";
  out["motion"] = "forward 0.4 m/s, lean rate 0.3 rad/s at 0.7 Hz, heading rate 0.6 rad/s at 0.25 Hz";
  const auto sequence = testing::approach_sequence(options.frames, options.start_m, options.end_m);
  for (const Condition& condition : conditions()) {
    Score pipeline_score, plain_score;
    for (int r = 0; r < options.repeats; ++r) {
      sim::CameraConfig camera = condition.camera;
      camera.seed = 1 + static_cast<std::uint64_t>(r);  // another noise, light and clutter draw per repeat
      testing::Scene scene(camera);
      DetectorConfig config;
      config.threads = options.threads;
      server::vision::FramePipeline pipeline(config);
      pipeline.set_camera(camera.intrinsics);
      server::vision::TagDetector plain(config);  // libapriltag's defaults: decimate 2
      const server::vision::CornerUndistortion undistortion(camera.intrinsics);
      const int correct_before[2] = {pipeline_score.correct, plain_score.correct};
      const int attempts_before[2] = {pipeline_score.attempts, plain_score.attempts};
      for (std::size_t i = 0; i < sequence.size(); ++i) {
        testing::TagPlacement placement = sequence[i];
        placement.tag_id = kBoxTagId;
        scene.set_motion(robot_motion(i));
        const testing::RenderedTag frame = scene.render(placement);
        if (!frame.visible) continue;
        const cv::Mat decoded = cv::imdecode(testing::encode_jpeg(frame.gray, options.jpeg_quality), cv::IMREAD_GRAYSCALE);
        const auto result = pipeline.process_gray(static_cast<std::uint32_t>(i), static_cast<std::int64_t>(i) * kFramePeriodUs, decoded);
        pipeline_score.detect_ms.push_back(result.timings.detect_ms);
        pipeline_score.add(result.tags, frame);
        const auto start = Clock::now();
        std::vector<TagDetection> tags = plain.detect(decoded);
        undistortion.apply(tags);
        plain_score.detect_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        plain_score.add(tags, frame);
      }
      Score* scores[2] = {&pipeline_score, &plain_score};
      for (int k = 0; k < 2; ++k) {
        const int attempts = scores[k]->attempts - attempts_before[k];
        scores[k]->repeat_recall.push_back(attempts > 0 ? static_cast<double>(scores[k]->correct - correct_before[k]) / attempts : 0.0);
      }
    }
    out["conditions"][condition.name] = {{"pipeline_roi", pipeline_score.json()},
                                         {"apriltag_decimate2", plain_score.json()}};
  }
  return out;
}

}  // namespace fogbot::bench
