#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <stdexcept>
#include <string>

#include "server/vision/detection_worker.hpp"
#include "server/vision/detector_config.hpp"
#include "server/vision/frame_pipeline.hpp"
#include "server/vision/tag_detector.hpp"

namespace fogbot::server::vision {
namespace {

TEST(DetectorConfig, DefaultsAreLibapriltagDefaultsAndValid) {
  // libapriltag 3.3 defaults (apriltag.c, apriltag_detector_create): quad_decimate 2.0, nthreads 1, refine_edges on, sharpening 0.25.
  const DetectorConfig config;
  EXPECT_EQ(config.family, "tag36h11");
  EXPECT_FLOAT_EQ(config.quad_decimate, 2.0f);
  EXPECT_EQ(config.threads, 1);
  EXPECT_TRUE(config.refine_edges);
  EXPECT_DOUBLE_EQ(config.decode_sharpening, 0.25);
  EXPECT_TRUE(config.use_roi);
  EXPECT_NO_THROW(config.validate());
}

struct BadCase {
  const char* field;
  std::function<void(DetectorConfig&)> spoil;
};

TEST(DetectorConfig, EachBadFieldIsRejectedByNameInEveryConstructor) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::vector<BadCase> cases{
      {"family", [](DetectorConfig& c) { c.family = "tag99h99"; }},
      {"family", [](DetectorConfig& c) { c.family = ""; }},
      {"quad_decimate", [](DetectorConfig& c) { c.quad_decimate = 0.5f; }},
      {"quad_decimate", [nan](DetectorConfig& c) { c.quad_decimate = nan; }},
      {"quad_decimate", [](DetectorConfig& c) { c.quad_decimate = 9.0f; }},
      {"threads", [](DetectorConfig& c) { c.threads = 0; }},
      {"threads", [](DetectorConfig& c) { c.threads = 17; }},
      {"decode_sharpening", [](DetectorConfig& c) { c.decode_sharpening = -0.1; }},
      {"decode_sharpening", [](DetectorConfig& c) { c.decode_sharpening = std::numeric_limits<double>::infinity(); }},
      {"quad_sigma", [](DetectorConfig& c) { c.quad_sigma = -1.0f; }},
      {"max_hamming", [](DetectorConfig& c) { c.max_hamming = 3; }},
      {"max_hamming", [](DetectorConfig& c) { c.max_hamming = -1; }},
      {"roi_decimate", [](DetectorConfig& c) { c.roi_decimate = 0.0f; }},
      {"roi_decimate_above_px", [](DetectorConfig& c) { c.roi_decimate_above_px = 0.0f; }},
      {"roi_margin_fraction", [](DetectorConfig& c) { c.roi_margin_fraction = -0.5f; }},
      {"roi_min_margin_px", [](DetectorConfig& c) { c.roi_min_margin_px = -1; }},
      {"full_search_every_frames", [](DetectorConfig& c) { c.full_search_every_frames = -1; }},
      {"track_max_age_us", [](DetectorConfig& c) { c.track_max_age_us = 0; }},
      {"track_max_missed_frames", [](DetectorConfig& c) { c.track_max_missed_frames = -1; }},
      {"track_max_jump_sizes", [nan](DetectorConfig& c) { c.track_max_jump_sizes = nan; }},
      {"acquire_bands", [](DetectorConfig& c) { c.acquire_bands = 17; }},
      {"acquire_band_overlap_px", [](DetectorConfig& c) { c.acquire_band_overlap_px = -2; }},
      {"max_jpeg_bytes", [](DetectorConfig& c) { c.max_jpeg_bytes = 0; }},
      {"max_width_px", [](DetectorConfig& c) { c.max_width_px = 8; }},
      {"max_height_px", [](DetectorConfig& c) { c.max_height_px = 100000; }},
      {"max_tags_per_frame", [](DetectorConfig& c) { c.max_tags_per_frame = 0; }},
  };
  for (const auto& bad : cases) {
    DetectorConfig config;
    bad.spoil(config);
    try {
      config.validate();
      ADD_FAILURE() << "accepted a bad " << bad.field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad.field), std::string::npos) << e.what();
    }
    EXPECT_THROW(TagDetector{config}, std::invalid_argument) << bad.field;
    EXPECT_THROW(FramePipeline{config}, std::invalid_argument) << bad.field;
    EXPECT_THROW(DetectionWorker{config}, std::invalid_argument) << bad.field;
  }
}

TEST(DetectorConfig, EverySupportedFamilyConstructs) {
  for (const auto& family : supported_families()) {
    DetectorConfig config;
    config.family = family;
    EXPECT_NO_THROW(TagDetector{config}) << family;
  }
}

TEST(TagDetector, BlankAndTinyImagesGiveNoDetections) {
  TagDetector detector{DetectorConfig{}};
  const cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(128));
  EXPECT_TRUE(detector.detect(blank).empty());
  // Regions are clipped to the image; under 16 px on a side nothing is searched.
  EXPECT_TRUE(detector.detect_region(blank, cv::Rect(630, 470, 50, 50), 1.0f).empty());
  EXPECT_TRUE(detector.detect_region(blank, cv::Rect(-100, -100, 50, 50), 1.0f).empty());
  const cv::Mat tiny(8, 8, CV_8UC1, cv::Scalar(0));
  EXPECT_TRUE(detector.detect(tiny).empty());
}

}  // namespace
}  // namespace fogbot::server::vision
