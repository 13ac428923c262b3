// fogbot-bench-vision: the server's detection pipeline (ROI tracking) against plain libapriltag calls
// (decimate 2 and decimate 1) on the same rendered frames: a sequence approaching the tag from 6 m to
// 0.5 m with sway and up to 20 degrees of yaw. Prints JSON: per-frame detection time (median, p90,
// spread over repeats), recall, corner error, and the ratio of each baseline to the pipeline.
//
// Then, under "camera_effects", the same sequence through each effect of the realistic camera alone
// and all together (bench/vision_effects.hpp); --effects 0 leaves that out.
//
//   fogbot-bench-vision [--frames N] [--repeats R] [--threads T] [--jpeg-quality Q] [--noise SIGMA]
//                       [--blur SIGMA_PX] [--start-m M] [--end-m M] [--effects 0|1]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "bench/vision_effects.hpp"
#include "common/percentiles.hpp"
#include "server/vision/frame_pipeline.hpp"
#include "server/vision/tag_detector.hpp"
#include "tests/server/vision/vision_scene.hpp"

namespace {

using fogbot::server::vision::DetectionResult;
using fogbot::server::vision::DetectorConfig;
using fogbot::server::vision::FramePipeline;
using fogbot::server::vision::TagDetection;
using fogbot::server::vision::TagDetector;
namespace testing = fogbot::server::vision::testing;
using Clock = std::chrono::steady_clock;

// A detection counts as correct when its id matches and its corners are within this of the truth.
constexpr double kCorrectCornerErrorPx = 2.0;
constexpr int64_t kFramePeriodUs = 66'667;  // 15 Hz

struct Options {
  int frames = 120;
  int repeats = 3;
  int threads = 1;
  int jpeg_quality = 80;
  double noise_sigma = 2.0;  // grey levels
  double blur_px = 0.0;      // Gaussian defocus sigma
  double start_m = 6.0;      // the approach starts here ...
  double end_m = 0.5;        // ... and ends here
  bool effects = true;       // the realistic camera's conditions too
};

Options parse(int argc, char** argv) {
  Options options;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    const int value = std::atoi(argv[i + 1]);
    if (flag == "--frames") options.frames = std::clamp(value, 2, 10000);
    else if (flag == "--repeats") options.repeats = std::clamp(value, 1, 100);
    else if (flag == "--threads") options.threads = std::clamp(value, 1, 16);
    else if (flag == "--jpeg-quality") options.jpeg_quality = std::clamp(value, 1, 100);
    else if (flag == "--noise") options.noise_sigma = std::clamp(std::atof(argv[i + 1]), 0.0, 50.0);
    else if (flag == "--blur") options.blur_px = std::clamp(std::atof(argv[i + 1]), 0.0, 10.0);
    else if (flag == "--start-m") options.start_m = std::clamp(std::atof(argv[i + 1]), 0.3, 30.0);
    else if (flag == "--end-m") options.end_m = std::clamp(std::atof(argv[i + 1]), 0.3, 30.0);
    else if (flag == "--effects") options.effects = value != 0;
  }
  return options;
}

// Nearest-rank percentiles (fogbot::stats); 0 for an empty sample.
double quantile(const std::vector<double>& v, double q) { return fogbot::stats::percentile(v, q); }

struct Method {
  std::string name;
  std::vector<double> detect_ms;            // all frames of all repeats
  std::vector<double> repeat_median_ms;     // one per repeat
  std::vector<double> corner_error_px;      // correct detections
  std::vector<int> found;                   // per frame index: count of repeats with a correct detection
  int correct = 0;
  int attempts = 0;
  int roi_frames = 0;
};

const TagDetection* find_tag(const std::vector<TagDetection>& tags, int id) {
  for (const auto& t : tags) {
    if (t.id == id) return &t;
  }
  return nullptr;
}

void score(Method& m, std::size_t index, const std::vector<TagDetection>& tags, const testing::RenderedTag& truth,
           int id) {
  ++m.attempts;
  const TagDetection* tag = find_tag(tags, id);
  if (tag == nullptr) return;
  const double error = testing::median_corner_error_px(tag->corners_px, truth.truth_px);
  if (error > kCorrectCornerErrorPx) return;
  ++m.correct;
  ++m.found[index];
  m.corner_error_px.push_back(error);
}

nlohmann::json summary(const Method& m) {
  nlohmann::json j;
  j["detect_ms_median"] = quantile(m.detect_ms, 0.5);
  j["detect_ms_p90"] = quantile(m.detect_ms, 0.9);
  j["detect_ms_max"] = quantile(m.detect_ms, 1.0);
  j["repeat_median_ms_min"] = quantile(m.repeat_median_ms, 0.0);
  j["repeat_median_ms_max"] = quantile(m.repeat_median_ms, 1.0);
  j["recall"] = m.attempts > 0 ? static_cast<double>(m.correct) / m.attempts : 0.0;
  j["corner_error_px_median"] = quantile(m.corner_error_px, 0.5);
  j["corner_error_px_p90"] = quantile(m.corner_error_px, 0.9);
  j["frames"] = m.attempts;
  return j;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options options = parse(argc, argv);
    testing::Scene scene(options.noise_sigma, 1, options.blur_px);
    const auto sequence = testing::approach_sequence(options.frames, options.start_m, options.end_m);
    std::vector<testing::RenderedTag> frames;
    std::vector<std::vector<uint8_t>> jpegs;
    for (const auto& placement : sequence) {
      frames.push_back(scene.render(placement));
      jpegs.push_back(testing::encode_jpeg(frames.back().gray, options.jpeg_quality));
    }
    // The detectors see the decoded JPEG, as the server does; truth stays the renderer's.
    std::vector<cv::Mat> decoded;
    std::vector<double> decode_ms;
    for (const auto& jpeg : jpegs) {
      const auto start = Clock::now();
      decoded.push_back(cv::imdecode(jpeg, cv::IMREAD_GRAYSCALE));
      decode_ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
    }

    std::vector<Method> methods(3);
    methods[0].name = "pipeline_roi";
    methods[1].name = "apriltag_decimate2";
    methods[2].name = "apriltag_decimate1";
    for (auto& m : methods) m.found.assign(frames.size(), 0);

    DetectorConfig pipeline_config;
    pipeline_config.threads = options.threads;
    DetectorConfig d2 = pipeline_config;
    d2.quad_decimate = 2.0f;
    DetectorConfig d1 = pipeline_config;
    d1.quad_decimate = 1.0f;

    for (int r = 0; r < options.repeats; ++r) {
      FramePipeline pipeline(pipeline_config);  // fresh tracks each repeat
      TagDetector plain2(d2);
      TagDetector plain1(d1);
      std::vector<std::vector<double>> repeat_ms(methods.size());
      // Interleaved frame by frame, so that load from other processes hits all methods alike.
      for (std::size_t i = 0; i < frames.size(); ++i) {
        const int id = sequence[i].tag_id;
        const int64_t capture_us = static_cast<int64_t>(i) * kFramePeriodUs;
        const DetectionResult result = pipeline.process_gray(static_cast<uint32_t>(i), capture_us, decoded[i]);
        repeat_ms[0].push_back(result.timings.total_ms);
        methods[0].roi_frames += result.timings.used_roi;
        score(methods[0], i, result.tags, frames[i], id);

        auto start = Clock::now();
        const auto tags2 = plain2.detect(decoded[i]);
        repeat_ms[1].push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        score(methods[1], i, tags2, frames[i], id);

        start = Clock::now();
        const auto tags1 = plain1.detect(decoded[i]);
        repeat_ms[2].push_back(std::chrono::duration<double, std::milli>(Clock::now() - start).count());
        score(methods[2], i, tags1, frames[i], id);
      }
      for (std::size_t k = 0; k < methods.size(); ++k) {
        methods[k].detect_ms.insert(methods[k].detect_ms.end(), repeat_ms[k].begin(), repeat_ms[k].end());
        methods[k].repeat_median_ms.push_back(quantile(repeat_ms[k], 0.5));
      }
    }

    nlohmann::json out;
    out["benchmark"] = "vision_pipeline";
    out["frames"] = options.frames;
    out["repeats"] = options.repeats;
    out["threads"] = options.threads;
    out["jpeg_quality"] = options.jpeg_quality;
    out["noise_sigma"] = options.noise_sigma;
    out["blur_px"] = options.blur_px;
    out["start_m"] = options.start_m;
    out["end_m"] = options.end_m;
    out["image"] = "640x480 grey, f = 600 px, tag 0.16 m, 6 m -> 0.5 m, sway 0.3 m, yaw up to 20 deg";
    out["correct_if_corner_error_below_px"] = kCorrectCornerErrorPx;
    out["decode_ms_median"] = quantile(decode_ms, 0.5);
    out["decode_ms_p90"] = quantile(decode_ms, 0.9);
    for (const auto& m : methods) out["methods"][m.name] = summary(m);
    out["methods"]["pipeline_roi"]["roi_frame_fraction"] =
        static_cast<double>(methods[0].roi_frames) / std::max(1, methods[0].attempts);
    const double pipeline_median = quantile(methods[0].detect_ms, 0.5);
    const double pipeline_p90 = quantile(methods[0].detect_ms, 0.9);
    for (std::size_t k = 1; k < methods.size(); ++k) {
      out["speedup_vs_" + methods[k].name]["median"] = quantile(methods[k].detect_ms, 0.5) / pipeline_median;
      out["speedup_vs_" + methods[k].name]["p90"] = quantile(methods[k].detect_ms, 0.9) / pipeline_p90;
    }
    // Recall by distance band (lo, hi]: where decimation 2 loses the far tag.
    const std::vector<std::pair<double, double>> bands{{8.0, 30.0}, {6.0, 8.0}, {4.0, 6.0}, {2.0, 4.0}, {0.0, 2.0}};
    for (const auto& [lo, hi] : bands) {
      const std::string key = std::to_string(static_cast<int>(lo)) + "_to_" + std::to_string(static_cast<int>(std::round(hi))) + "_m";
      for (const auto& m : methods) {
        int found = 0, total = 0;
        for (std::size_t i = 0; i < frames.size(); ++i) {
          if (sequence[i].distance_m > lo && sequence[i].distance_m <= hi + 1e-9) {
            found += m.found[i];
            total += options.repeats;
          }
        }
        if (total > 0) out["recall_by_distance"][key][m.name] = static_cast<double>(found) / total;
      }
    }
    if (options.effects) {
      out["camera_effects"] = fogbot::bench::measure_camera_effects(fogbot::bench::EffectsOptions{
          options.frames, options.repeats, options.threads, options.jpeg_quality, options.start_m, options.end_m});
    }
    std::cout << out.dump(2) << std::endl;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fogbot-bench-vision: " << e.what() << std::endl;
    return 1;
  }
}
