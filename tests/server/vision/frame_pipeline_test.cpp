// FramePipeline: decode errors as values, and the ROI / fallback / acquisition strategy on rendered
// frames with ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "server/vision/frame_pipeline.hpp"
#include "tests/server/vision/vision_scene.hpp"

namespace fogbot::server::vision {
namespace {

using testing::Scene;
using testing::TagPlacement;

constexpr int64_t kFramePeriodUs = 66'667;  // 15 Hz camera

bool has_id(const DetectionResult& result, int id) {
  return std::any_of(result.tags.begin(), result.tags.end(), [id](const TagDetection& t) { return t.id == id; });
}

TEST(FramePipeline, BadJpegIsACountedErrorValueNotAnException) {
  DetectorConfig config;
  config.max_jpeg_bytes = 200'000;
  config.max_width_px = 1000;
  config.max_height_px = 1000;
  FramePipeline pipeline(config);
  Scene scene;
  TagPlacement placement;
  const auto good = testing::encode_jpeg(scene.render(placement).gray);

  struct Case {
    std::vector<uint8_t> bytes;
    FrameError expected;
  };
  std::vector<Case> cases;
  cases.push_back({{}, FrameError::empty});
  cases.push_back({std::vector<uint8_t>(300'000, 0xFF), FrameError::too_large});
  cases.push_back({std::vector<uint8_t>(5000, 0x42), FrameError::not_jpeg});
  cases.push_back({std::vector<uint8_t>(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(good.size() / 2)),
                   FrameError::not_jpeg});  // truncated: no EOI
  // A valid-looking header announcing 4000 x 4000: refused before decoding.
  cases.push_back({{0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x0B, 0x08, 0x0F, 0xA0, 0x0F, 0xA0, 0x01, 0x01, 0x11, 0x00, 0xFF, 0xD9},
                   FrameError::bad_dimensions});
  // A header with no tables or scan: libjpeg cannot decode it.
  cases.push_back({{0xFF, 0xD8, 0xFF, 0xC0, 0x00, 0x0B, 0x08, 0x00, 0x10, 0x00, 0x10, 0x01, 0x01, 0x11, 0x00, 0xFF, 0xD9},
                   FrameError::decode_failed});

  uint64_t expected_errors = 0;
  for (const auto& c : cases) {
    std::optional<DetectionResult> result;
    EXPECT_NO_THROW(result = pipeline.process(1, 0, c.bytes));
    EXPECT_FALSE(result.has_value());
    EXPECT_EQ(pipeline.last_error(), c.expected) << to_string(c.expected) << " got " << to_string(pipeline.last_error());
    ++expected_errors;
    EXPECT_EQ(pipeline.stats().decode_errors, expected_errors);
  }
  // Corrupted entropy data (bytes flipped in the middle) must not throw either; libjpeg may still
  // return an image, which is then searched.
  auto corrupted = good;
  for (std::size_t i = corrupted.size() / 3; i < corrupted.size() / 3 + 200; ++i) corrupted[i] ^= 0x5A;
  EXPECT_NO_THROW(pipeline.process(2, 0, corrupted));
  // And a good frame after all that is processed normally.
  const auto result = pipeline.process(3, 123, good);
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(pipeline.last_error(), FrameError::none);
  EXPECT_EQ(result->frame_id, 3u);
  EXPECT_EQ(result->capture_us, 123);
  EXPECT_EQ(result->width_px, 640);
  EXPECT_EQ(result->height_px, 480);
  EXPECT_TRUE(has_id(*result, placement.tag_id));
  EXPECT_GT(result->timings.decode_ms, 0.0);
  EXPECT_GE(result->timings.total_ms, result->timings.decode_ms + result->timings.detect_ms);
}

TEST(FramePipeline, RoiTrackingFindsTheTagAsWellAsFullFrameDetection) {
  // 60 frames approaching from 6 m to 0.5 m with sway and up to 20 degrees of yaw. The ROI pipeline
  // must find the tag in every frame where full-frame decimate-1 detection does (except while it
  // acquires the far tag: at most acquire_bands = 3 frames), with the same corner accuracy, and search
  // through the ROI in most frames.
  Scene scene;
  DetectorConfig roi_config;
  FramePipeline roi(roi_config);
  DetectorConfig full_config;
  full_config.use_roi = false;
  full_config.quad_decimate = 1.0f;
  FramePipeline full(full_config);

  const auto sequence = testing::approach_sequence(60);
  int full_found = 0, roi_found = 0, roi_frames = 0, missed_after_acquisition = 0;
  bool acquired = false;
  std::vector<double> roi_errors;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const auto frame = scene.render(sequence[i]);
    ASSERT_TRUE(frame.visible) << i;
    const int64_t capture_us = static_cast<int64_t>(i) * kFramePeriodUs;
    const auto a = full.process_gray(static_cast<uint32_t>(i), capture_us, frame.gray);
    const auto b = roi.process_gray(static_cast<uint32_t>(i), capture_us, frame.gray);
    const bool in_full = has_id(a, sequence[i].tag_id);
    const bool in_roi = has_id(b, sequence[i].tag_id);
    full_found += in_full;
    roi_found += in_roi;
    roi_frames += b.timings.used_roi;
    acquired = acquired || in_roi;
    if (acquired && in_full && !in_roi) ++missed_after_acquisition;
    if (in_roi) roi_errors.push_back(testing::median_corner_error_px(b.tags[0].corners_px, frame.truth_px));
  }
  EXPECT_EQ(full_found, 60);
  EXPECT_GE(roi_found, full_found - 3);
  EXPECT_EQ(missed_after_acquisition, 0);
  EXPECT_GE(roi_frames, 45);  // 60 frames, minus acquisition and the periodic full searches (every 15)
  std::sort(roi_errors.begin(), roi_errors.end());
  ASSERT_FALSE(roi_errors.empty());
  EXPECT_LT(roi_errors[roi_errors.size() / 2], 0.25);
  EXPECT_EQ(roi.stats().decode_errors, 0u);
}

TEST(FramePipeline, LostTagFallsBackToTheFullFrameAndAJumpIsFoundInTheSameFrame) {
  Scene scene;
  FramePipeline pipeline(DetectorConfig{});
  TagPlacement left;
  left.distance_m = 1.5;
  left.lateral_m = 0.5;  // 200 px left of centre
  TagPlacement right = left;
  right.lateral_m = -0.5;

  // Frame 0: nothing tracked, full-frame search finds the tag.
  auto r0 = pipeline.process_gray(0, 0, scene.render(left).gray);
  EXPECT_FALSE(r0.timings.used_roi);
  ASSERT_TRUE(has_id(r0, left.tag_id));
  // Frame 1: searched through the ROI, found there, no fallback, one detector call.
  auto r1 = pipeline.process_gray(1, kFramePeriodUs, scene.render(left).gray);
  EXPECT_TRUE(r1.timings.used_roi);
  EXPECT_FALSE(r1.timings.used_full_fallback);
  EXPECT_EQ(r1.timings.detector_calls, 1);
  EXPECT_TRUE(has_id(r1, left.tag_id));
  // Frame 2: the tag jumped 400 px; the ROI misses, the full-frame fallback finds it in this frame.
  auto r2 = pipeline.process_gray(2, 2 * kFramePeriodUs, scene.render(right).gray);
  EXPECT_TRUE(r2.timings.used_roi);
  EXPECT_TRUE(r2.timings.used_full_fallback);
  EXPECT_EQ(r2.timings.detector_calls, 2);
  ASSERT_TRUE(has_id(r2, right.tag_id));
  EXPECT_GT(r2.tags[0].centre_px.x, 320.0f);  // world -y (the camera's right) is the image's right
  // Frames 3, 4, 5: the tag is gone. The track coasts for track_max_missed_frames = 2 frames, so
  // frames 3..5 each search the ROI, fall back to the full frame and find nothing; after frame 5 the
  // track is dropped.
  const cv::Mat empty = scene.render_empty();
  for (uint32_t i = 3; i <= 5; ++i) {
    const auto r = pipeline.process_gray(i, i * kFramePeriodUs, empty);
    EXPECT_TRUE(r.timings.used_roi) << i;
    EXPECT_TRUE(r.timings.used_full_fallback) << i;
    EXPECT_TRUE(r.tags.empty()) << i;
    EXPECT_EQ(pipeline.tracker().tracking(), i < 5) << i;
  }
  // Frame 6: nothing tracked, so no ROI: a full-frame search plus one acquisition band.
  auto r6 = pipeline.process_gray(6, 6 * kFramePeriodUs, empty);
  EXPECT_FALSE(r6.timings.used_roi);
  EXPECT_EQ(r6.timings.detector_calls, 2);
  EXPECT_EQ(pipeline.stats().full_fallbacks, 4u);  // frames 2, 3, 4, 5
  EXPECT_EQ(pipeline.stats().band_searches, 1u);   // only frame 6: the ROI path searches no bands
  // Frame 7: the tag is back where it was: found by the full-frame search, tracked again.
  auto r7 = pipeline.process_gray(7, 7 * kFramePeriodUs, scene.render(left).gray);
  EXPECT_FALSE(r7.timings.used_roi);
  EXPECT_TRUE(has_id(r7, left.tag_id));
  EXPECT_TRUE(pipeline.tracker().tracking());
}

TEST(FramePipeline, FarTagIsAcquiredByFullResolutionBandsThenTrackedAtFullResolution) {
  // At 6 m the tag is 16 px: under what decimation 2 finds reliably (docs/vision.md). With 3 bands one of
  // every 3 frames searches the tag's band at full resolution, so it is acquired within 3 frames,
  // then tracked in the ROI at decimation 1 in every frame.
  Scene scene;
  DetectorConfig config;
  FramePipeline pipeline(config);
  TagPlacement far;
  far.distance_m = 6.0;
  far.yaw_deg = 10.0;
  int first_found = -1;
  for (int i = 0; i < 10; ++i) {
    const auto result = pipeline.process_gray(static_cast<uint32_t>(i), i * kFramePeriodUs, scene.render(far).gray);
    if (has_id(result, far.tag_id) && first_found < 0) first_found = i;
    if (first_found >= 0 && i > first_found) {
      EXPECT_TRUE(has_id(result, far.tag_id)) << i;
      EXPECT_TRUE(result.timings.used_roi) << i;
    }
  }
  ASSERT_GE(first_found, 0);
  EXPECT_LT(first_found, 3);

  // Without bands and without ROI, decimation 2 alone: count its finds for comparison (not asserted
  // to fail: it may find a 16 px tag on a clean frame; the band guarantee is what matters).
  DetectorConfig plain;
  plain.use_roi = false;
  FramePipeline baseline(plain);
  const auto r = baseline.process_gray(0, 0, scene.render(far).gray);
  RecordProperty("decimate2_finds_16px_tag", has_id(r, far.tag_id) ? "yes" : "no");
}

TEST(FramePipeline, PeriodicFullSearchAndResolutionChange) {
  // full_search_every_frames = 3: frame 0 is a full search (nothing tracked); frames 1..3 search the
  // ROI only; frame 4 (more than 3 ROI-only frames since the last full search) searches the ROI and
  // then the full frame (2 detector calls), and so on: calls 1 1 1 1 2 1 1 1 2.
  Scene scene;
  DetectorConfig config;
  config.full_search_every_frames = 3;
  FramePipeline pipeline(config);
  TagPlacement placement;
  placement.distance_m = 1.0;
  const auto frame = scene.render(placement).gray;
  std::vector<int> calls;
  std::vector<bool> used_roi;
  for (int i = 0; i < 9; ++i) {
    const auto r = pipeline.process_gray(static_cast<uint32_t>(i), i * kFramePeriodUs, frame);
    calls.push_back(r.timings.detector_calls);
    used_roi.push_back(r.timings.used_roi);
    EXPECT_FALSE(r.timings.used_full_fallback);
    EXPECT_EQ(r.tags.size(), 1u);  // the merge does not duplicate the tag
  }
  EXPECT_EQ(calls, (std::vector<int>{1, 1, 1, 1, 2, 1, 1, 1, 2}));
  EXPECT_EQ(used_roi, (std::vector<bool>{false, true, true, true, true, true, true, true, true}));

  // A frame of another size resets the tracker: no ROI on it.
  cv::Mat half;
  cv::resize(frame, half, cv::Size(320, 240));
  const auto r = pipeline.process_gray(8, 8 * kFramePeriodUs, half);
  EXPECT_FALSE(r.timings.used_roi);
  EXPECT_EQ(r.width_px, 320);
}

TEST(FramePipeline, WithoutRoiEveryFrameIsAFullSearch) {
  Scene scene;
  DetectorConfig config;
  config.use_roi = false;
  FramePipeline pipeline(config);
  TagPlacement placement;
  const auto frame = scene.render(placement).gray;
  for (int i = 0; i < 3; ++i) {
    const auto r = pipeline.process_gray(static_cast<uint32_t>(i), i * kFramePeriodUs, frame);
    EXPECT_FALSE(r.timings.used_roi);
    EXPECT_EQ(r.timings.detector_calls, 1);
    EXPECT_TRUE(has_id(r, placement.tag_id));
  }
  EXPECT_EQ(pipeline.stats().full_searches, 3u);
  EXPECT_EQ(pipeline.stats().roi_frames, 0u);
}

TEST(FramePipeline, ARestoredTrackingStateSearchesTheNextFrameAsTheOriginalWould) {
  // Ten frames of the approach through one pipeline; its state restored into a fresh one, the next
  // frames are searched the same way (through the ROI) with the same result. Without the state a
  // fresh pipeline searches the full frame.
  Scene scene;
  const auto sequence = testing::approach_sequence(20, 3.0, 1.0);
  FramePipeline original(DetectorConfig{});
  for (std::size_t i = 0; i < 10; ++i) {
    original.process_gray(static_cast<uint32_t>(i), static_cast<int64_t>(i) * kFramePeriodUs, scene.render(sequence[i]).gray);
  }
  FramePipeline restored(DetectorConfig{});
  restored.restore_tracking(original.tracking_state());
  FramePipeline fresh(DetectorConfig{});
  for (std::size_t i = 10; i < 14; ++i) {
    const auto gray = scene.render(sequence[i]).gray;
    const int64_t capture_us = static_cast<int64_t>(i) * kFramePeriodUs;
    const auto a = original.process_gray(static_cast<uint32_t>(i), capture_us, gray);
    const auto b = restored.process_gray(static_cast<uint32_t>(i), capture_us, gray);
    EXPECT_TRUE(a.timings.used_roi) << i;
    EXPECT_EQ(a.timings.used_roi, b.timings.used_roi) << i;
    EXPECT_EQ(a.timings.detector_calls, b.timings.detector_calls) << i;
    ASSERT_EQ(a.tags.size(), b.tags.size()) << i;
    for (std::size_t t = 0; t < a.tags.size(); ++t) {
      EXPECT_EQ(a.tags[t].id, b.tags[t].id);
      EXPECT_EQ(a.tags[t].corners_px, b.tags[t].corners_px);
    }
    if (i == 10) {
      EXPECT_FALSE(fresh.process_gray(10, capture_us, gray).timings.used_roi);
    }
  }
}

}  // namespace
}  // namespace fogbot::server::vision
