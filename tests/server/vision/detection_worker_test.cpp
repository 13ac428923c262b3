// DetectionWorker: the thread around FramePipeline. The newest-frame-wins logic itself is tested
// deterministically in latest_slot_test.cpp; here only facts that hold whatever the thread timing.
#include <gtest/gtest.h>

#include <chrono>
#include <vector>

#include "server/vision/detection_worker.hpp"
#include "tests/server/vision/vision_scene.hpp"

namespace fogbot::server::vision {
namespace {

using namespace std::chrono_literals;
using testing::Scene;
using testing::TagPlacement;

// Generous: the worker needs a few ms a frame; this only bounds a hang.
constexpr auto kTimeout = 10s;

TEST(DetectionWorker, RunsAtTheRequestedPriorityAndStillDetects) {
  // The server runs its workers at SCHED_IDLE: the frame is still processed (this machine has spare
  // time between frames), and the worker says the kernel took the class.
  Scene scene;
  TagPlacement placement;
  const auto jpeg = testing::encode_jpeg(scene.render(placement).gray);
  DetectionWorker worker(DetectorConfig{}, ThreadPriority::idle);
  worker.submit(7, 0, jpeg);
  const auto result = worker.wait_result(kTimeout);
  ASSERT_TRUE(result.has_value());
  ASSERT_EQ(result->tags.size(), 1u);
  EXPECT_EQ(result->tags[0].id, placement.tag_id);
  EXPECT_TRUE(worker.priority_applied());
}

TEST(DetectionWorker, ProcessesASubmittedFrame) {
  Scene scene;
  TagPlacement placement;
  const auto jpeg = testing::encode_jpeg(scene.render(placement).gray);
  DetectionWorker worker(DetectorConfig{});
  EXPECT_FALSE(worker.take_result().has_value());
  worker.submit(42, 1'000'000, jpeg);
  const auto result = worker.wait_result(kTimeout);
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->frame_id, 42u);
  EXPECT_EQ(result->capture_us, 1'000'000);
  ASSERT_EQ(result->tags.size(), 1u);
  EXPECT_EQ(result->tags[0].id, placement.tag_id);
  EXPECT_GE(result->timings.queue_ms, 0.0);
  EXPECT_GT(result->timings.total_ms, 0.0);
  ASSERT_TRUE(worker.wait_idle(kTimeout));
  const auto stats = worker.stats();
  EXPECT_EQ(stats.submitted, 1u);
  EXPECT_EQ(stats.processed, 1u);
  EXPECT_EQ(stats.dropped, 0u);
  // Taken once: nothing left.
  EXPECT_FALSE(worker.take_result().has_value());
}

TEST(DetectionWorker, BurstKeepsOnlyTheNewestAndAccountsForEveryFrame) {
  // 20 frames submitted back to back: whatever the timing, each is either processed or dropped
  // (submitted = processed + dropped), and the last one is never dropped (nothing replaces it), so the
  // newest result after the worker is idle is frame 19.
  Scene scene;
  TagPlacement placement;
  const auto jpeg = testing::encode_jpeg(scene.render(placement).gray);
  DetectionWorker worker(DetectorConfig{});
  for (uint32_t id = 0; id < 20; ++id) worker.submit(id, static_cast<int64_t>(id) * 66'667, jpeg);
  ASSERT_TRUE(worker.wait_idle(kTimeout));
  const auto stats = worker.stats();
  EXPECT_EQ(stats.submitted, 20u);
  EXPECT_EQ(stats.processed + stats.dropped, 20u);
  EXPECT_EQ(stats.processed, 1 + stats.results_overwritten);  // one result left to take
  const auto result = worker.take_result();
  ASSERT_TRUE(result.has_value());
  EXPECT_EQ(result->frame_id, 19u);
}

TEST(DetectionWorker, BadAndOversizedFramesAreCountedNotThrown) {
  DetectorConfig config;
  config.max_jpeg_bytes = 1000;
  DetectionWorker worker(config);
  EXPECT_NO_THROW(worker.submit(1, 0, std::vector<uint8_t>(500, 0x11)));  // garbage: decode error
  ASSERT_TRUE(worker.wait_idle(kTimeout));
  EXPECT_NO_THROW(worker.submit(2, 0, std::vector<uint8_t>(5000, 0x11)));  // refused at submit
  ASSERT_TRUE(worker.wait_idle(kTimeout));
  const auto stats = worker.stats();
  EXPECT_EQ(stats.submitted, 2u);
  EXPECT_EQ(stats.rejected, 1u);
  EXPECT_EQ(stats.processed, 1u);
  EXPECT_EQ(stats.decode_errors, 1u);
  EXPECT_FALSE(worker.take_result().has_value());
}

TEST(DetectionWorker, DestroysCleanlyWithWorkPending) {
  // The destructor stops and joins even with a frame queued (nothing to assert beyond not hanging
  // or crashing, which the test run itself checks; the counters show the frame was accepted).
  Scene scene;
  const auto jpeg = testing::encode_jpeg(scene.render(TagPlacement{}).gray);
  auto worker = std::make_unique<DetectionWorker>(DetectorConfig{});
  worker->submit(1, 0, jpeg);
  worker->submit(2, 0, jpeg);
  EXPECT_EQ(worker->stats().submitted, 2u);
  worker.reset();
  EXPECT_EQ(worker, nullptr);
}

TEST(DetectionWorker, TrackingStateIsPublishedAfterEachFrameAndARestoreIsSeenAtOnce) {
  Scene scene;
  TagPlacement placement;
  const auto jpeg = testing::encode_jpeg(scene.render(placement).gray);
  DetectionWorker worker(DetectorConfig{});
  EXPECT_TRUE(worker.tracking_state().tracker.tracks.empty());
  worker.submit(1, 1'000, jpeg);
  ASSERT_TRUE(worker.wait_result(kTimeout).has_value());
  ASSERT_TRUE(worker.wait_idle(kTimeout));
  const TrackingState after = worker.tracking_state();
  ASSERT_EQ(after.tracker.tracks.size(), 1u);
  EXPECT_EQ(after.tracker.tracks[0].last.id, placement.tag_id);
  EXPECT_EQ(after.tracker.last_update_us, 1'000);
  EXPECT_EQ(after.frame_size, cv::Size(640, 480));
  // Another worker continues from it: its first frame is searched through the ROI.
  DetectionWorker next(DetectorConfig{});
  next.restore_tracking(after);
  EXPECT_EQ(next.tracking_state().tracker.last_update_us, 1'000);  // before any frame
  next.submit(2, 60'000, jpeg);
  const auto result = next.wait_result(kTimeout);
  ASSERT_TRUE(result.has_value());
  EXPECT_TRUE(result->timings.used_roi);
}

}  // namespace
}  // namespace fogbot::server::vision
