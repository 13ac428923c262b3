#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <vector>

#include "console/camera_feed.hpp"

namespace fogbot::console {
namespace {

protocol::Detections one_tag() {
  protocol::Detections d;
  d.count = 1;
  d.tags[0].corners_px = {60, 40, 100, 40, 100, 80, 60, 80};
  return d;
}

std::vector<std::uint8_t> grey_jpeg(int width, int height) {
  const cv::Mat image(height, width, CV_8UC1, cv::Scalar(128));
  std::vector<std::uint8_t> jpeg;
  cv::imencode(".jpg", image, jpeg);
  return jpeg;
}

// A clock sync that has not heard the server yet: no capture time can be converted.
const protocol::ClockSync kNoSync;

// The server's clock 5 s ahead of ours: ping at 1 ms, 10 ms each way, answered at once:
// offset ((t1 - t0) + (t2 - t3)) / 2 = (5'010'000 + 4'990'000) / 2 = 5 s.
protocol::ClockSync server_5s_ahead() {
  protocol::ClockSync clock;
  clock.add(1'000, 5'011'000, 5'011'000, 21'000);
  return clock;
}

// Feeds every fragment of one frame (all but the last `withheld`), stamped capture_us; returns the
// bytes the feed handed back for the last one fed.
std::vector<std::uint8_t> feed_frame(CameraFeed& feed, std::uint32_t frame_id, const std::vector<std::uint8_t>& jpeg,
                                     std::int64_t now_us, std::int64_t capture_us = 0,
                                     const protocol::ClockSync& clock = kNoSync, std::size_t max_data = 1000,
                                     std::size_t withheld = 0) {
  std::vector<std::uint8_t> completed;
  const protocol::FrameInfo info{frame_id, capture_us, 160, 120};
  const std::size_t count = protocol::fragment_count(jpeg.size(), max_data);
  std::size_t fed = 0;
  protocol::for_each_fragment(
      info, jpeg,
      [&](const protocol::FrameFragment& fragment) {
        if (fed++ >= count - withheld) return;
        const auto bytes = feed.on_fragment(fragment, now_us, clock);
        completed.assign(bytes.begin(), bytes.end());
      },
      max_data);
  return completed;
}

TEST(CameraOverlay, CentresTheTargetAndOutlinesOnlyAFreshTag) {
  // 160 x 120 pixels: the centre is ((160 - 1) / 2, (120 - 1) / 2) = (79.5, 59.5).
  const ImageOverlay fresh = camera_overlay(160, 120, 80, one_tag(), true);
  EXPECT_TRUE(fresh.centre_line);
  EXPECT_DOUBLE_EQ(fresh.target_centre_x_px, 79.5);
  EXPECT_DOUBLE_EQ(fresh.target_centre_y_px, 59.5);
  EXPECT_DOUBLE_EQ(fresh.target_size_px, 80);
  ASSERT_TRUE(fresh.tag_corners_px);
  EXPECT_DOUBLE_EQ((*fresh.tag_corners_px)[1].x, 100);
  EXPECT_DOUBLE_EQ((*fresh.tag_corners_px)[3].y, 80);
  EXPECT_FALSE(camera_overlay(160, 120, 80, one_tag(), false).tag_corners_px);
  EXPECT_FALSE(camera_overlay(160, 120, 80, protocol::Detections{}, true).tag_corners_px);
}

TEST(CameraOverlay, ScalesTheCamerasPixelsToTheSmallerView) {
  // A 640 px camera seen in a 160 px view: scale 1/4. Corner (60, 40) of the camera image is at
  // (60 + 0.5) / 4 - 0.5 = 14.625, (40 + 0.5) / 4 - 0.5 = 9.625; the 80 px target box is 20 px.
  protocol::Detections d = one_tag();
  d.width_px = 640;
  d.height_px = 480;
  d.tags[0].id = 5;
  const ImageOverlay overlay = camera_overlay(160, 120, 80, d, true);
  EXPECT_DOUBLE_EQ(overlay.target_size_px, 20);
  ASSERT_TRUE(overlay.tag_corners_px);
  EXPECT_DOUBLE_EQ((*overlay.tag_corners_px)[0].x, 14.625);
  EXPECT_DOUBLE_EQ((*overlay.tag_corners_px)[0].y, 9.625);
  EXPECT_EQ(overlay.tag_id, 5);
  // Detections of the view's own size leave everything as it is.
  d.width_px = 160;
  EXPECT_DOUBLE_EQ(camera_overlay(160, 120, 80, d, true).target_size_px, 80);
}

TEST(CameraFeed, DecodesCompletedFramesAndRendersTheLatest) {
  CameraFeed feed(true);
  ConsoleView view;
  feed.render(20, 10, 0, 0, view);
  EXPECT_EQ(view.camera_title, " camera: no frame ");  // nothing before the first frame
  const auto jpeg = grey_jpeg(160, 120);
  EXPECT_EQ(feed_frame(feed, 1, jpeg, 1'000'000), jpeg);
  EXPECT_EQ(feed.completed(), 1U);
  EXPECT_EQ(feed.decoded(), 1U);
  // Rendered 0.25 s after the frame arrived, into 20 x 10 cells (20 x 20 pixels): 160 x 120 scales
  // by 20 / 160 = 0.125 to 20 x 15 pixels, rounded up to 16 pixels = 8 whole cells.
  feed.render(20, 10, 0, 1'250'000, view);
  EXPECT_EQ(view.camera.cols, 20);
  EXPECT_EQ(view.camera.rows, 8);
  // No capture time (no clock sync yet): the title says so and shows the time since it arrived.
  EXPECT_EQ(view.camera_title, " camera ? ms, 0 % lost, arrived 250 ms ago ");
}

TEST(CameraFeed, CountsAnUndecodableFrameAndKeepsThePreviousOne) {
  CameraFeed feed(true);
  feed_frame(feed, 1, grey_jpeg(160, 120), 0);
  const std::vector<std::uint8_t> garbage(300, 0x42);
  EXPECT_EQ(feed_frame(feed, 2, garbage, 100'000), garbage);  // still recorded as it came
  EXPECT_EQ(feed.completed(), 2U);
  EXPECT_EQ(feed.decoded(), 1U);
  EXPECT_EQ(feed.undecodable(), 1U);
  ConsoleView view;
  feed.render(20, 10, 0, 200'000, view);
  // The first frame's arrival 0.2 s before; the undecodable one counts as lost: 1 of 2.
  EXPECT_EQ(view.camera_title, " camera ? ms, 50 % lost, arrived 200 ms ago ");
  EXPECT_EQ(feed.quality().snapshot(200'000).lost, 1U);
}

TEST(CameraFeed, TheTitleShowsTheAgeSinceTakenThroughTheServersClock) {
  // Taken at 6.000 s on the server's clock (5 s ahead): 1.000 s on ours. Arrived at 1.080 s,
  // rendered at 1.100 s: 100 ms old since taken; 80 ms old on arrival for the report.
  CameraFeed feed(true);
  const protocol::ClockSync clock = server_5s_ahead();
  ASSERT_EQ(clock.offset_us(), 5'000'000);
  feed_frame(feed, 1, grey_jpeg(160, 120), 1'080'000, 6'000'000, clock);
  ConsoleView view;
  feed.render(20, 10, 0, 1'100'000, view);
  EXPECT_EQ(view.camera_title, " camera 100 ms, 0 % lost ");
  EXPECT_DOUBLE_EQ(feed.quality().arrival_ages().median_ms, 80);
  // A view stamped 0 (the server had no clock sync with the robot) has no age, whatever our clock.
  feed_frame(feed, 2, grey_jpeg(160, 120), 1'200'000, 0, clock);
  feed.render(20, 10, 0, 1'230'000, view);
  EXPECT_EQ(view.camera_title, " camera ? ms, 0 % lost, arrived 30 ms ago ");
}

TEST(CameraFeed, AFrameBegunAndEvictedByANewerOneCountsAsLost) {
  // 100-byte fragments: frame 1 misses its last fragment; frame 2 completes and evicts it.
  CameraFeed feed(true);
  const auto jpeg = grey_jpeg(160, 120);
  ASSERT_GT(protocol::fragment_count(jpeg.size(), 100), 1U);
  EXPECT_TRUE(feed_frame(feed, 1, jpeg, 0, 0, kNoSync, 100, 1).empty());
  EXPECT_EQ(feed.quality().snapshot(0).lost, 0U);  // not yet: its last fragment may still come
  EXPECT_EQ(feed_frame(feed, 2, jpeg, 50'000, 0, kNoSync, 100), jpeg);
  const ViewQualitySnapshot s = feed.quality().snapshot(60'000);
  EXPECT_EQ(s.received, 1U);
  EXPECT_EQ(s.lost, 1U);
  EXPECT_DOUBLE_EQ(s.window_lost_share, 0.5);
}

TEST(CameraFeed, HeadlessReassemblesWithoutDecoding) {
  CameraFeed feed(false);
  const auto jpeg = grey_jpeg(160, 120);
  EXPECT_EQ(feed_frame(feed, 1, jpeg, 0), jpeg);
  EXPECT_EQ(feed.completed(), 1U);
  EXPECT_EQ(feed.decoded(), 0U);
  ConsoleView view;
  feed.render(20, 10, 0, 0, view);
  EXPECT_TRUE(view.camera.cells.empty());
}

}  // namespace
}  // namespace fogbot::console
