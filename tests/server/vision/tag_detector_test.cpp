// TagDetector on frames of the simulated camera (f = 600 px, 640x480), against its ground truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <thread>
#include <vector>

#include "server/vision/tag_detector.hpp"
#include "tests/server/vision/vision_scene.hpp"

namespace fogbot::server::vision {
namespace {

using testing::RenderedTag;
using testing::Scene;
using testing::TagPlacement;

DetectorConfig decimate(float d) {
  DetectorConfig config;
  config.quad_decimate = d;
  return config;
}

const TagDetection* find_id(const std::vector<TagDetection>& tags, int id) {
  const auto it = std::find_if(tags.begin(), tags.end(), [id](const TagDetection& t) { return t.id == id; });
  return it == tags.end() ? nullptr : &*it;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : (v[(v.size() - 1) / 2] + v[v.size() / 2]) / 2.0;
}

TEST(TagDetector, FindsTheTagWithSubPixelCornersInOpenCvConvention) {
  // Tags from 1 to 3 m (96 to 32 px), turned up to 20 degrees. After removing libapriltag's half
  // pixel, the median corner error must be under 0.5 px in every frame (libapriltag: 0.03 to 0.07 px
  // median for libapriltag on clean frames); the same corners shifted back by (+0.5, +0.5) are off by
  // about 0.5 * sqrt(2) = 0.71 px, which shows the correction has the right sign.
  Scene scene;
  TagDetector detector(decimate(2.0f));
  std::vector<double> corrected, uncorrected;
  for (double distance : {1.0, 1.5, 2.0, 3.0}) {
    for (double yaw : {-20.0, -10.0, 0.0, 10.0, 20.0}) {
      TagPlacement placement;
      placement.distance_m = distance;
      placement.yaw_deg = yaw;
      placement.lateral_m = 0.1;
      const RenderedTag frame = scene.render(placement);
      ASSERT_TRUE(frame.visible);
      const auto tags = detector.detect(frame.gray);
      const TagDetection* tag = find_id(tags, placement.tag_id);
      ASSERT_NE(tag, nullptr) << "distance " << distance << " yaw " << yaw;
      EXPECT_EQ(tags.size(), 1u);
      EXPECT_EQ(tag->hamming, 0);
      const double error = testing::median_corner_error_px(tag->corners_px, frame.truth_px);
      EXPECT_LT(error, 0.5) << "distance " << distance << " yaw " << yaw;
      corrected.push_back(error);
      auto shifted = tag->corners_px;
      for (auto& p : shifted) p += cv::Point2f(0.5f, 0.5f);
      uncorrected.push_back(testing::median_corner_error_px(shifted, frame.truth_px));
      EXPECT_NEAR(tag->centre_px.x, frame.truth_centre_px.x, 0.5);
      EXPECT_NEAR(tag->centre_px.y, frame.truth_centre_px.y, 0.5);
      // size = mean edge length: about f * s / Z = 600 * 0.16 / distance (less when turned).
      EXPECT_NEAR(tag->size_px, 96.0 / distance, 0.1 * 96.0 / distance);
    }
  }
  const double corrected_median = median(corrected);
  const double uncorrected_median = median(uncorrected);
  RecordProperty("median_corner_error_px", std::to_string(corrected_median));
  EXPECT_LT(corrected_median, 0.25);
  EXPECT_GT(uncorrected_median, 0.4);
  EXPECT_LT(corrected_median, uncorrected_median / 2.0);
}

TEST(TagDetector, FullResolutionCoversTheRangeOfThePaper) {
  // The paper: recognised up to 6 m and 20 degrees off the normal; with f = 600 px the
  // 0.16 m tag is 600 * 0.16 / 6 = 16 px at 6 m and 192 px at 0.5 m. Decimation 1 must find it
  // everywhere in that range.
  Scene scene;
  TagDetector detector(decimate(1.0f));
  for (double distance : {0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0}) {
    for (double yaw : {-20.0, 0.0, 20.0}) {
      TagPlacement placement;
      placement.distance_m = distance;
      placement.yaw_deg = yaw;
      const RenderedTag frame = scene.render(placement);
      ASSERT_TRUE(frame.visible);
      const auto tags = detector.detect(frame.gray);
      const TagDetection* tag = find_id(tags, placement.tag_id);
      ASSERT_NE(tag, nullptr) << "distance " << distance << " yaw " << yaw;
      EXPECT_LT(testing::median_corner_error_px(tag->corners_px, frame.truth_px), 0.5)
          << "distance " << distance << " yaw " << yaw;
    }
  }
}

TEST(TagDetector, RegionSearchGivesTheSameCornersInFullFrameCoordinates) {
  // The ROI view shares the frame's pixels with an offset, so corners must agree with the full-frame
  // search at the same decimation to well under a tenth of a pixel.
  Scene scene;
  TagDetector detector(decimate(1.0f));
  TagPlacement placement;
  placement.distance_m = 2.0;
  placement.lateral_m = 0.4;  // left of centre
  placement.yaw_deg = 10.0;
  const RenderedTag frame = scene.render(placement);
  const auto full = detector.detect(frame.gray);
  ASSERT_EQ(full.size(), 1u);
  const cv::Rect region(static_cast<int>(full[0].centre_px.x) - 60, static_cast<int>(full[0].centre_px.y) - 50, 120, 100);
  const auto roi = detector.detect_region(frame.gray, region, 1.0f);
  ASSERT_EQ(roi.size(), 1u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(roi[0].corners_px[k].x, full[0].corners_px[k].x, 0.05);
    EXPECT_NEAR(roi[0].corners_px[k].y, full[0].corners_px[k].y, 0.05);
  }
  // A region away from the tag finds nothing.
  EXPECT_TRUE(detector.detect_region(frame.gray, cv::Rect(500, 300, 120, 120), 1.0f).empty());
}

TEST(TagDetector, WrongFamilyFindsNothing) {
  Scene scene;
  DetectorConfig config;
  config.family = "tag25h9";
  TagDetector detector(config);
  TagPlacement placement;
  placement.distance_m = 1.0;
  EXPECT_TRUE(detector.detect(scene.render(placement).gray).empty());
}

TEST(TagDetector, DetectorsOfOneKindShareOneDecodeTableThatOutlivesEachOfThem) {
  Scene scene;
  TagPlacement placement;
  placement.distance_m = 1.5;
  const RenderedTag frame = scene.render(placement);
  const std::size_t before = live_decode_tables();
  DetectorConfig one_bit;
  one_bit.max_hamming = 1;
  {
    auto first = std::make_unique<TagDetector>(DetectorConfig{});
    EXPECT_EQ(live_decode_tables(), before + 1);
    TagDetector second{DetectorConfig{}};
    EXPECT_EQ(live_decode_tables(), before + 1) << "the second detector of the same kind built its own table";
    TagDetector other_bits{one_bit};
    EXPECT_EQ(live_decode_tables(), before + 2) << "a table for other correction bits is a table of its own";
    // The first detector goes; the table it built stays for the others, which still decode with it.
    first.reset();
    EXPECT_EQ(live_decode_tables(), before + 2);
    // Used from two threads at once, each with its own detector: the table is only read.
    std::vector<int> found(2, 0);
    std::thread a([&] {
      for (int i = 0; i < 10; ++i) found[0] += find_id(second.detect(frame.gray), placement.tag_id) != nullptr;
    });
    std::thread b([&] {
      for (int i = 0; i < 10; ++i) found[1] += find_id(other_bits.detect(frame.gray), placement.tag_id) != nullptr;
    });
    a.join();
    b.join();
    EXPECT_EQ(found[0], 10);
    EXPECT_EQ(found[1], 10);
  }
  EXPECT_EQ(live_decode_tables(), before) << "the last detector of a kind frees its table";
  // Built again on demand, and it decodes.
  TagDetector again{DetectorConfig{}};
  EXPECT_EQ(live_decode_tables(), before + 1);
  EXPECT_NE(find_id(again.detect(frame.gray), placement.tag_id), nullptr);
}

}  // namespace
}  // namespace fogbot::server::vision
