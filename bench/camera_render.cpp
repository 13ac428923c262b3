// fogbot-bench-camera: per-frame cost of CameraRenderer::render (box on a table, a person behind,
// noise on) with the tag 2 m and 0.5 m away, against a naive renderer's core step measured in the same
// run: cv::warpPerspective of the tag texture over the whole 640x480 frame (about 1.5 ms full frame
// vs 0.26 ms for the tag's box only), and the cost of each effect of the realistic camera. Prints JSON.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "common/percentiles.hpp"
#include "sim/camera/renderer.hpp"

namespace {

using fogbot::sim::BoxView;
using fogbot::sim::CameraConfig;
using fogbot::sim::CameraRenderer;
using fogbot::sim::PersonView;
using fogbot::sim::Pose3;
using fogbot::sim::SceneView;
using fogbot::sim::TableView;

struct Stats {
  double median_ms = 0.0;
  double p10_ms = 0.0;
  double p90_ms = 0.0;
};

Stats stats_of(std::vector<double> samples_ms) {
  // Nearest-rank percentiles (fogbot::stats).
  std::sort(samples_ms.begin(), samples_ms.end());
  const auto at = [&](double q) { return fogbot::stats::percentile_of_sorted(samples_ms, q); };
  return {at(0.5), at(0.1), at(0.9)};
}

nlohmann::json to_json(const Stats& stats) {
  return {{"median_ms", stats.median_ms}, {"p10_ms", stats.p10_ms}, {"p90_ms", stats.p90_ms}};
}

template <typename Function>
Stats time_each(int iterations, Function&& function) {
  std::vector<double> samples_ms;
  samples_ms.reserve(static_cast<std::size_t>(iterations));
  for (int i = 0; i < iterations; ++i) {
    const auto start = std::chrono::steady_clock::now();
    function();
    const auto stop = std::chrono::steady_clock::now();
    samples_ms.push_back(std::chrono::duration<double, std::milli>(stop - start).count());
  }
  return stats_of(std::move(samples_ms));
}

struct Scene {
  Pose3 camera;
  SceneView view;
};

// The robot's camera 0.5 m up looking along +x; the box on a table with its tag distance_m ahead,
// turned 10 degrees; the carrier 1 m behind the box.
Scene make_scene(double distance_m) {
  Scene scene;
  scene.camera.rotation = fogbot::sim::forward_left_up_from_optical();
  scene.camera.translation_m = Eigen::Vector3d(0.0, 0.0, 0.5);
  BoxView box;
  box.size_m = Eigen::Vector3d(0.3, 0.35, 0.3);
  box.tag_id = 3;
  box.world_from_box.rotation = Eigen::AngleAxisd(0.17, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  // Tag centre at the camera's height so it stays in view at 0.5 m.
  box.world_from_box.translation_m = Eigen::Vector3d(distance_m + 0.15, 0.02, 0.5);
  TableView table;
  table.size_m = Eigen::Vector3d(0.8, 0.6, 0.35);
  table.world_from_table.translation_m = Eigen::Vector3d(distance_m + 0.4, 0.02, 0.35);
  PersonView person;
  person.world_from_person.translation_m = Eigen::Vector3d(distance_m + 1.2, -0.5, 0.0);
  scene.view.box = box;
  scene.view.table = table;
  scene.view.person = person;
  return scene;
}

}  // namespace

int main() {
  constexpr int kIterations = 400;
  constexpr int kWarmup = 20;
  CameraConfig config;  // 640x480, noise 2, no blur, grey
  CameraRenderer renderer(config);
  nlohmann::json report;
  report["benchmark"] = "camera_render";
  report["frame"] = {{"width_px", config.intrinsics.width_px}, {"height_px", config.intrinsics.height_px}};
  report["iterations"] = kIterations;
  report["opencv_threads"] = cv::getNumThreads();

  // A 10x10 tag bitmap upsampled 16x, as a naive renderer would warp it.
  cv::Mat tag_texture(160, 160, CV_8UC1, cv::Scalar(230));
  cv::rectangle(tag_texture, cv::Rect(16, 16, 128, 128), cv::Scalar(12), cv::FILLED);
  cv::rectangle(tag_texture, cv::Rect(48, 48, 32, 48), cv::Scalar(230), cv::FILLED);

  // OpenCV splits large warps over its thread pool; on a loaded 2-core machine waiting for the second
  // core shows up in the tail, so both the default pool and a single thread are measured.
  const int default_threads = cv::getNumThreads();
  for (const int threads : {default_threads, 1}) {
  cv::setNumThreads(threads);
  nlohmann::json& part = report[threads == 1 ? "opencv_1_thread" : "opencv_default_threads"];
  for (const double distance_m : {2.0, 0.5}) {
    const Scene scene = make_scene(distance_m);
    const fogbot::sim::TagCorners corners = renderer.project_tag(scene.camera, *scene.view.box);
    cv::Mat frame;
    for (int i = 0; i < kWarmup; ++i) {
      renderer.render_into(frame, scene.camera, scene.view);
    }
    const Stats render = time_each(kIterations, [&] { renderer.render_into(frame, scene.camera, scene.view); });
    const Stats render_new_mat = time_each(kIterations, [&] { frame = renderer.render(scene.camera, scene.view); });

    // Baseline: the homography from the texture's black square to the projected corners (p[0..3] are
    // bottom-left, bottom-right, top-right, top-left), warped over the full frame.
    const std::vector<cv::Point2f> source = {{16.0F, 144.0F}, {144.0F, 144.0F}, {144.0F, 16.0F}, {16.0F, 16.0F}};
    std::vector<cv::Point2f> target;
    for (const auto& corner : corners.corners_px) {
      target.emplace_back(static_cast<float>(corner.x()), static_cast<float>(corner.y()));
    }
    const cv::Mat homography = cv::getPerspectiveTransform(source, target);
    cv::Mat naive_frame(config.intrinsics.height_px, config.intrinsics.width_px, CV_8UC1, cv::Scalar(128));
    const Stats naive = time_each(kIterations, [&] {
      cv::warpPerspective(tag_texture, naive_frame, homography, naive_frame.size(), cv::INTER_LINEAR,
                          cv::BORDER_TRANSPARENT);
    });
    const std::string key = distance_m == 2.0 ? "tag_2m" : "tag_0_5m";
    part[key] = {{"tag_width_px", (corners.corners_px[1] - corners.corners_px[0]).norm()},
                   {"render_into", to_json(render)},
                   {"render_new_mat", to_json(render_new_mat)},
                   {"baseline_full_frame_warp_only", to_json(naive)},
                   {"ratio_baseline_over_render_median", naive.median_ms / render.median_ms},
                   {"simulated_seconds_per_wall_second_at_15hz_camera_only", 1000.0 / (15.0 * render.median_ms)}};
  }
  }
  // The realistic camera (docs/camera.md, "Realism"): each effect alone and all together, tag 2 m,
  // OpenCV on one thread, the camera turning at 0.5 rad/s and rocking at 0.2 rad/s (motion blur).
  cv::setNumThreads(1);
  const Scene scene = make_scene(2.0);
  fogbot::sim::CameraMotion motion;
  motion.angular_radps = Eigen::Vector3d(0.2, -0.5, 0.0);
  auto realism_case = [&](const CameraConfig& camera) {
    CameraRenderer realistic(camera);
    cv::Mat frame;
    realistic.set_camera_motion(motion);
    for (int i = 0; i < kWarmup; ++i) realistic.render_into(frame, scene.camera, scene.view);
    return to_json(time_each(kIterations, [&] { realistic.render_into(frame, scene.camera, scene.view); }));
  };
  report["realism_tag_2m_1_thread"]["clean"] = realism_case(config);
  for (const fogbot::sim::CameraEffect effect : fogbot::sim::kAllCameraEffects) {
    report["realism_tag_2m_1_thread"][fogbot::sim::to_string(effect)] =
        realism_case(fogbot::sim::with_camera_effect(config, effect));
  }
  report["realism_tag_2m_1_thread"]["all"] =
      realism_case(fogbot::sim::with_camera_preset(config, fogbot::sim::CameraPreset::realistic, 3));
  cv::setNumThreads(default_threads);
  std::cout << report.dump(2) << std::endl;
  return 0;
}
