#include <gtest/gtest.h>

#include <stdexcept>

#include "console/core/view_quality.hpp"

namespace fogbot::console {
namespace {

TEST(ViewQuality, RefusesABadWindow) {
  EXPECT_THROW(ViewQuality(ViewQualityConfig{0}), std::invalid_argument);
  EXPECT_THROW(ViewQuality(ViewQualityConfig{-1}), std::invalid_argument);
  EXPECT_THROW(ViewQuality(ViewQualityConfig{601'000'000}), std::invalid_argument);
  EXPECT_NO_THROW(ViewQuality(ViewQualityConfig{1}));
}

TEST(ViewQuality, NothingBeforeTheFirstFrame) {
  const ViewQuality quality;
  const ViewQualitySnapshot s = quality.snapshot(1'000'000);
  EXPECT_FALSE(s.have_frame);
  EXPECT_FALSE(s.age_ms);
  EXPECT_EQ(s.received, 0U);
  EXPECT_DOUBLE_EQ(s.window_lost_share, 0);
  EXPECT_EQ(camera_title(s), " camera: no frame ");
}

TEST(ViewQuality, TheAgeRunsFromTheCaptureNotTheArrival) {
  // Taken at 1.000 s, arrived at 1.090 s: 90 ms old on arrival; at 1.120 s the frame on screen is
  // 120 ms old and arrived 30 ms ago.
  ViewQuality quality;
  quality.on_frame(1'090'000, 1'000'000);
  const ViewQualitySnapshot s = quality.snapshot(1'120'000);
  ASSERT_TRUE(s.age_ms);
  EXPECT_DOUBLE_EQ(*s.age_ms, 120);
  EXPECT_DOUBLE_EQ(s.since_arrival_ms, 30);
  EXPECT_EQ(camera_title(s), " camera 120 ms, 0 % lost ");
  EXPECT_DOUBLE_EQ(quality.arrival_ages().median_ms, 90);
}

TEST(ViewQuality, WithoutACaptureTimeTheTitleSaysSoAndShowsTheArrival) {
  ViewQuality quality;
  quality.on_frame(1'000'000, 500'000);
  quality.on_frame(2'000'000, std::nullopt);  // the newest frame carried no capture time
  const ViewQualitySnapshot s = quality.snapshot(2'080'000);
  EXPECT_FALSE(s.age_ms);  // not the previous frame's age
  EXPECT_EQ(camera_title(s), " camera ? ms, 0 % lost, arrived 80 ms ago ");
  EXPECT_EQ(quality.arrival_ages().samples, 1U);  // only the frame with a capture time
}

TEST(ViewQuality, LossIsOverTheWindowOnly) {
  // Window 5 s. At 0 s: 10 lost. From 1 s: 30 frames, one each 100 ms (1.0 .. 3.9 s), and 1 lost
  // at 2 s. At 4 s all count: 11 lost of 41, 26.8 %. At 5.5 s the 10 lost at 0 s and the frames
  // before 0.5 s (none) are out: 1 lost of 31 = 3.2 %, titled 3 %.
  ViewQuality quality;
  quality.on_lost(0, 10);
  for (int i = 0; i < 30; ++i) quality.on_frame(1'000'000 + i * 100'000, 900'000 + i * 100'000);
  quality.on_lost(2'000'000, 1);
  ViewQualitySnapshot s = quality.snapshot(4'000'000);
  EXPECT_EQ(s.window_received, 30U);
  EXPECT_EQ(s.window_lost, 11U);
  EXPECT_NEAR(s.window_lost_share, 11.0 / 41.0, 1e-12);
  s = quality.snapshot(5'500'000);
  EXPECT_EQ(s.window_lost, 1U);
  EXPECT_EQ(s.window_received, 30U);
  EXPECT_NEAR(s.window_lost_share, 1.0 / 31.0, 1e-12);
  EXPECT_EQ(s.lost, 11U);  // ever
  EXPECT_EQ(s.received, 30U);
  // The newest frame was taken at 3.8 s: 1.7 s old at 5.5 s.
  EXPECT_EQ(camera_title(s), " camera 1700 ms, 3 % lost ");
  // Long after, nothing is in the window.
  EXPECT_DOUBLE_EQ(quality.snapshot(20'000'000).window_lost_share, 0);
}

TEST(ViewQuality, LongAgesInSecondsAndNegativeAgesAsZero) {
  ViewQuality quality;
  quality.on_frame(0, -12'345'000);
  EXPECT_EQ(camera_title(quality.snapshot(0)), " camera 12.3 s, 0 % lost ");
  // The clock offset's error larger than the path: a capture "after" the arrival shows as 0.
  quality.on_frame(1'000'000, 1'004'000);
  EXPECT_EQ(camera_title(quality.snapshot(1'001'000)), " camera 0 ms, 0 % lost ");
}

TEST(ViewQuality, TheRingsAreBounded) {
  // More lost at once than the event ring holds: the counts stay exact, the window holds the ring.
  ViewQuality quality;
  quality.on_lost(0, 10'000);
  const ViewQualitySnapshot s = quality.snapshot(1);
  EXPECT_EQ(s.lost, 10'000U);
  EXPECT_EQ(s.window_lost, ViewQuality::kEvents);
  // 2000 frames aged 0 .. 1999 ms: only the last 1024 (976 .. 1999 ms) are summarized; nearest-rank
  // median of 1024 values is the 512th: 976 + 511 = 1487 ms; p90 the 922nd (ceil 921.6): 1897 ms.
  for (int i = 0; i < 2000; ++i) quality.on_frame(10'000'000, 10'000'000 - i * 1000);
  const ViewAgeSummary ages = quality.arrival_ages();
  EXPECT_EQ(ages.samples, ViewQuality::kAgeSamples);
  EXPECT_DOUBLE_EQ(ages.median_ms, 1487);
  EXPECT_DOUBLE_EQ(ages.p90_ms, 1897);
  EXPECT_DOUBLE_EQ(ages.max_ms, 1999);
}

}  // namespace
}  // namespace fogbot::console
