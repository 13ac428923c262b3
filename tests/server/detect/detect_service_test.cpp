// A robot's frames detected by workers, the search state travelling with each frame, against the
// node's own pipeline on the same frames: the same tags, bit for bit, so the same recall and the same
// corner accuracy. And the worker's handling of jobs: replies under the node's key, replays and
// strangers refused and counted.
#include "server/detect/detect_service.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <memory>
#include <tuple>
#include <vector>

#include "server/detect/detector_node.hpp"
#include "tests/server/vision/vision_scene.hpp"

namespace fogbot::server::detect {
namespace {

using vision::testing::Scene;

constexpr std::uint32_t kNode = 1, kRobot = 10;
constexpr std::int64_t kFramePeriodUs = 66'667;  // 15 Hz camera

struct Keys {
  protocol::Key node = protocol::generate_key();
  protocol::Key robot = protocol::generate_key();
  protocol::Keyring ring = [&] {
    protocol::Keyring r;
    r.add(kNode, protocol::PeerRole::server, node);
    r.add(kRobot, protocol::PeerRole::robot, robot);
    return r;
  }();
};

DetectorNodeConfig node_config() {
  DetectorNodeConfig c;
  c.servers = {"nats://127.0.0.1:4222"};  // not connected: serve() is called directly
  c.worker_id = 5;
  return c;
}

TEST(DetectService, WorkersGivenTheStateWithEachFrameDetectExactlyWhatTheNodeDetects) {
  // 60 frames approaching from 6 m to 0.5 m (the ROI test's sequence), as JPEG. The node's own
  // pipeline runs them in order; the offloaded path sends each through the codec to one of two
  // workers in turn (each with its own pipeline), carrying the state of the previous reply.
  Scene scene;
  const auto sequence = vision::testing::approach_sequence(60);
  Keys k;
  vision::FramePipeline local(vision::DetectorConfig{});
  DetectorNode worker_a(node_config(), k.ring), worker_b(node_config(), k.ring);
  vision::TrackingState carried;
  int local_found = 0, offloaded_found = 0, roi_frames = 0;
  double local_error_sum = 0, offloaded_error_sum = 0;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const auto frame = scene.render(sequence[i]);
    const auto jpeg = vision::testing::encode_jpeg(frame.gray);
    const auto frame_id = static_cast<std::uint32_t>(i);
    const std::int64_t capture_us = static_cast<std::int64_t>(i) * kFramePeriodUs;
    const auto mine = local.process(frame_id, capture_us, jpeg);
    ASSERT_TRUE(mine.has_value());

    // The node's settings travel with the job, as a node sends them.
    DetectJob job{kNode, 1000 + i, kRobot, frame_id, capture_us, 0, 250'000, camera::CameraModel{},
                  vision::DetectorConfig{}, carried, jpeg};
    const auto job_bytes = encode_job(job, k.node);
    ASSERT_FALSE(job_bytes.empty());
    std::uint32_t node_id = 0;
    const auto reply_bytes = (i % 2 == 0 ? worker_a : worker_b).serve(job_bytes, 0, node_id);
    EXPECT_EQ(node_id, kNode);
    const auto reply = decode_reply(reply_bytes, k.ring);
    ASSERT_TRUE(reply.ok()) << to_string(reply.reject) << " " << reply.field;
    ASSERT_EQ(reply.value.status, DetectStatus::ok);
    carried = reply.value.tracking;

    const auto& theirs = reply.value.result;
    EXPECT_EQ(theirs.frame_id, frame_id);
    EXPECT_EQ(theirs.timings.used_roi, mine->timings.used_roi) << i;
    roi_frames += theirs.timings.used_roi;
    ASSERT_EQ(theirs.tags.size(), mine->tags.size()) << i;
    for (std::size_t t = 0; t < theirs.tags.size(); ++t) {
      EXPECT_EQ(theirs.tags[t].id, mine->tags[t].id);
      EXPECT_EQ(theirs.tags[t].corners_px, mine->tags[t].corners_px) << i;
      EXPECT_EQ(theirs.tags[t].undistorted.corners_px, mine->tags[t].undistorted.corners_px) << i;
      EXPECT_EQ(theirs.tags[t].decision_margin, mine->tags[t].decision_margin) << i;
    }
    if (!mine->tags.empty()) {
      ++local_found;
      local_error_sum += vision::testing::median_corner_error_px(mine->tags[0].corners_px, frame.truth_px);
    }
    if (!theirs.tags.empty()) {
      ++offloaded_found;
      offloaded_error_sum += vision::testing::median_corner_error_px(theirs.tags[0].corners_px, frame.truth_px);
    }
  }
  EXPECT_GE(local_found, 57);  // the ROI test's bound: every frame but the acquisition's (3)
  EXPECT_EQ(offloaded_found, local_found);
  EXPECT_EQ(offloaded_error_sum, local_error_sum);
  EXPECT_GE(roi_frames, 45);  // the ROI tracking ran on the workers, from the carried state
  EXPECT_EQ(worker_a.counts().answered + worker_b.counts().answered, 60u);
}

TEST(DetectService, AJobsDetectorSettingsAreUsedInPlaceOfTheWorkers) {
  // The worker is started with --decimate 4 --no-roi; the node runs the defaults (decimate 2, ROI).
  // Over the approach the jobs carrying the node's settings must detect exactly what the node's own
  // pipeline does, and the ROI search runs although the worker's own flag turned it off.
  Scene scene;
  const auto sequence = vision::testing::approach_sequence(20);
  vision::DetectorConfig worker_config;
  worker_config.quad_decimate = 4.0f;
  worker_config.use_roi = false;
  DetectService worker(worker_config, 2);
  vision::FramePipeline local(vision::DetectorConfig{});
  vision::TrackingState carried;
  int roi_frames = 0;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const auto jpeg = vision::testing::encode_jpeg(scene.render(sequence[i]).gray);
    const auto frame_id = static_cast<std::uint32_t>(i);
    const std::int64_t capture_us = static_cast<std::int64_t>(i) * kFramePeriodUs;
    const auto mine = local.process(frame_id, capture_us, jpeg);
    ASSERT_TRUE(mine.has_value());
    DetectJob job{kNode, 1 + i, kRobot, frame_id, capture_us, 0, 250'000, camera::CameraModel{},
                  vision::DetectorConfig{}, carried, jpeg};
    const DetectReply r = worker.run(job);
    ASSERT_EQ(r.status, DetectStatus::ok);
    carried = r.tracking;
    ASSERT_EQ(r.result.tags.size(), mine->tags.size()) << i;
    for (std::size_t t = 0; t < mine->tags.size(); ++t) EXPECT_EQ(r.result.tags[t].corners_px, mine->tags[t].corners_px);
    EXPECT_EQ(r.result.timings.used_roi, mine->timings.used_roi) << i;
    roi_frames += r.result.timings.used_roi;
  }
  EXPECT_GE(roi_frames, 10);
  EXPECT_EQ(worker.stats().settings_changes, 1u);  // once, at the first job
  EXPECT_EQ(worker.pipeline_stats().built, 2u);     // its own at construction, the node's at the first job
  // A job with no settings (version 1) goes back to the worker's own: no ROI search.
  DetectJob old{kNode, 100, kRobot, 100, 0, 0, 250'000, camera::CameraModel{}, std::nullopt, carried,
                vision::testing::encode_jpeg(scene.render(sequence.back()).gray)};
  const DetectReply r = worker.run(old);
  ASSERT_EQ(r.status, DetectStatus::ok);
  EXPECT_FALSE(r.result.timings.used_roi);
  EXPECT_EQ(worker.stats().settings_changes, 2u);
  EXPECT_EQ(worker.pipeline_stats().built, 2u);  // its own pipeline was still cached: nothing built
  EXPECT_EQ(worker.pipeline_stats().hits, 20u);  // 19 of the node's after the first, and this one
}

TEST(DetectService, RobotsOfTwoSettingsInterleavedOnOneWorkerEachDetectWhatTheirNodeDetects) {
  // Three robots on one worker, their frames interleaved: A and C from a node of the default settings
  // (C's approach runs backwards, from 0.5 m out to 6 m), B from a node with decimation 3 and no ROI.
  // The worker keeps a pipeline per settings (A and C share one), yet each robot's frames must give
  // exactly what its own node's pipeline gives: the state travels with each job and nothing of the
  // pipeline's last robot is used.
  Scene scene;
  const auto sequence = vision::testing::approach_sequence(30);
  vision::DetectorConfig other;
  other.quad_decimate = 3.0f;
  other.use_roi = false;
  vision::DetectorConfig worker_own;
  worker_own.quad_decimate = 4.0f;  // the worker's flags are neither node's
  DetectService worker(worker_own, 7);
  struct Robot {
    std::uint32_t id;
    vision::DetectorConfig settings;
    bool backwards;
    vision::FramePipeline local;
    vision::TrackingState carried{};
    int found = 0, roi_frames = 0;
  };
  std::vector<std::unique_ptr<Robot>> robots;
  for (const auto& [id, settings, backwards] :
       {std::tuple{10u, vision::DetectorConfig{}, false}, std::tuple{11u, other, false}, std::tuple{12u, vision::DetectorConfig{}, true}}) {
    robots.push_back(std::make_unique<Robot>(Robot{id, settings, backwards, vision::FramePipeline(settings)}));
  }
  std::uint64_t job_id = 1;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    for (auto& robot : robots) {
      const auto& placement = robot->backwards ? sequence[sequence.size() - 1 - i] : sequence[i];
      const auto jpeg = vision::testing::encode_jpeg(scene.render(placement).gray);
      const auto frame_id = static_cast<std::uint32_t>(i);
      const std::int64_t capture_us = static_cast<std::int64_t>(i) * kFramePeriodUs;
      const auto mine = robot->local.process(frame_id, capture_us, jpeg);
      ASSERT_TRUE(mine.has_value());
      DetectJob job{kNode, job_id++, robot->id, frame_id, capture_us, 0, 250'000, camera::CameraModel{},
                    robot->settings, robot->carried, jpeg};
      const DetectReply r = worker.run(job);
      ASSERT_EQ(r.status, DetectStatus::ok);
      robot->carried = r.tracking;
      EXPECT_EQ(r.result.timings.used_roi, mine->timings.used_roi) << robot->id << " " << i;
      ASSERT_EQ(r.result.tags.size(), mine->tags.size()) << robot->id << " " << i;
      for (std::size_t t = 0; t < mine->tags.size(); ++t) {
        EXPECT_EQ(r.result.tags[t].id, mine->tags[t].id);
        EXPECT_EQ(r.result.tags[t].corners_px, mine->tags[t].corners_px) << robot->id << " " << i;
        EXPECT_EQ(r.result.tags[t].undistorted.corners_px, mine->tags[t].undistorted.corners_px);
        EXPECT_EQ(r.result.tags[t].decision_margin, mine->tags[t].decision_margin);
      }
      robot->found += !mine->tags.empty();
      robot->roi_frames += r.result.timings.used_roi;
    }
  }
  for (const auto& robot : robots) EXPECT_GE(robot->found, 25) << robot->id;  // the approach is in view
  EXPECT_GE(robots[0]->roi_frames, 20);  // the ROI search ran for A and C, from their own states
  EXPECT_GE(robots[2]->roi_frames, 20);
  EXPECT_EQ(robots[1]->roi_frames, 0);   // and never for B
  // Its own pipeline at construction, then one per node settings at its first job; every other job
  // a hit (90 jobs - 2 builds), although the settings changed at two jobs of every three.
  EXPECT_EQ(worker.pipeline_stats().built, 3u);
  EXPECT_EQ(worker.pipeline_stats().hits, 88u);
  EXPECT_EQ(worker.pipeline_stats().evicted, 0u);
  // The first job (the worker's own to A's), then A->B and B->C in each of the 30 rounds (C->A is no
  // change): 1 + 60.
  EXPECT_EQ(worker.stats().settings_changes, 61u);
}

TEST(DetectService, ACacheOfOneRebuildsAtEveryChangeAndStillDetectsTheSame) {
  // The bound at its smallest: two settings in turn through a cache of one evict each other at every
  // job, and the frames still give what the nodes' own pipelines give.
  Scene scene;
  const auto sequence = vision::testing::approach_sequence(6);
  vision::DetectorConfig other;
  other.quad_decimate = 3.0f;
  DetectService worker(vision::DetectorConfig{}, 8, 1);
  vision::FramePipeline local_default(vision::DetectorConfig{}), local_other(other);
  vision::TrackingState carried_default, carried_other;
  for (std::size_t i = 0; i < sequence.size(); ++i) {
    const auto jpeg = vision::testing::encode_jpeg(scene.render(sequence[i]).gray);
    const auto frame_id = static_cast<std::uint32_t>(i);
    for (int which = 0; which < 2; ++which) {
      auto& local = which == 0 ? local_default : local_other;
      auto& carried = which == 0 ? carried_default : carried_other;
      const auto mine = local.process(frame_id, 0, jpeg);
      ASSERT_TRUE(mine.has_value());
      DetectJob job{kNode, 1 + 2 * i + static_cast<std::uint64_t>(which), kRobot + static_cast<std::uint32_t>(which),
                    frame_id, 0, 0, 250'000, camera::CameraModel{}, which == 0 ? vision::DetectorConfig{} : other,
                    carried, jpeg};
      const DetectReply r = worker.run(job);
      ASSERT_EQ(r.status, DetectStatus::ok);
      carried = r.tracking;
      ASSERT_EQ(r.result.tags.size(), mine->tags.size());
      for (std::size_t t = 0; t < mine->tags.size(); ++t) EXPECT_EQ(r.result.tags[t].corners_px, mine->tags[t].corners_px);
    }
  }
  EXPECT_EQ(worker.pipelines_cached(), 1u);
  // Built: its own at construction, then at every job but the first (the defaults were cached).
  EXPECT_EQ(worker.pipeline_stats().built, 12u);
  EXPECT_EQ(worker.pipeline_stats().evicted, 11u);
  EXPECT_THROW(DetectService(vision::DetectorConfig{}, 1, 0), std::invalid_argument);
}

TEST(DetectService, ABadFrameOrCameraIsAReplyThatLeavesTheStateAsItWas) {
  DetectService service(vision::DetectorConfig{}, 3);
  DetectJob job;
  job.node_id = kNode;
  job.job_id = 1;
  job.robot_id = kRobot;
  job.tracking.frames_since_full = 6;
  job.jpeg = {1, 2, 3};
  DetectReply r = service.run(job);
  EXPECT_EQ(r.status, DetectStatus::frame_rejected);
  EXPECT_EQ(r.frame_error, vision::FrameError::not_jpeg);
  EXPECT_EQ(r.tracking.frames_since_full, 6);
  EXPECT_EQ(r.worker_id, 3u);
  job.camera.fx_px = -1;
  r = service.run(job);
  EXPECT_EQ(r.status, DetectStatus::bad_camera);
  EXPECT_EQ(r.tracking.frames_since_full, 6);
  EXPECT_EQ(service.stats().frames_rejected, 1u);
  EXPECT_EQ(service.stats().bad_camera, 1u);
}

TEST(DetectorNode, AnswersUnderTheNodesKeyAndCountsReplaysAndStrangers) {
  Keys k;
  DetectorNode worker(node_config(), k.ring);
  DetectJob job;
  job.node_id = kNode;
  job.job_id = 500;
  job.robot_id = kRobot;
  job.jpeg = {1, 2, 3};  // not a JPEG: answered as frame_rejected, still answered
  const auto bytes = encode_job(job, k.node);
  std::uint32_t node_id = 0;
  const auto reply = worker.serve(bytes, 0, node_id);
  ASSERT_FALSE(reply.empty());
  EXPECT_TRUE(decode_reply(reply, k.ring).ok());
  EXPECT_TRUE(worker.serve(bytes, 0, node_id).empty());  // the same job again: a replay
  EXPECT_EQ(worker.counts().replayed, 1u);
  job.job_id = 501;
  job.node_id = kRobot;  // a robot cannot send jobs
  EXPECT_TRUE(worker.serve(encode_job(job, k.robot), 0, node_id).empty());
  EXPECT_EQ(worker.counts().rejects[static_cast<std::size_t>(DetectReject::unknown_sender)], 1u);
  const std::vector<std::uint8_t> garbage(100, 0xAB);
  EXPECT_TRUE(worker.serve(garbage, 0, node_id).empty());
  EXPECT_EQ(worker.counts().rejects[static_cast<std::size_t>(DetectReject::bad_magic)], 1u);
  EXPECT_EQ(worker.counts().received, 4u);
  EXPECT_EQ(worker.counts().answered, 1u);
  EXPECT_EQ(worker.report()["jobs"]["rejected"]["unknown_sender"], 1);
}

TEST(DetectorNode, DropsAJobTakenAfterItsNodesDeadline) {
  // The node's clock runs 5 s ahead of the worker's. Job 1, sent at 5.000 s and taken at 0.001 s:
  // difference -4.999 s, the smallest yet, age 0. Job 2, sent at 5.100 s and taken at 0.401 s:
  // difference -4.699 s, 300 ms beyond the smallest, over its 250 ms budget: dropped, no reply.
  Keys k;
  DetectorNode worker(node_config(), k.ring);
  DetectJob job;
  job.node_id = kNode;
  job.robot_id = kRobot;
  job.budget_us = 250'000;
  job.jpeg = {1, 2, 3};
  std::uint32_t node_id = 0;
  job.job_id = 1;
  job.sent_us = 5'000'000;
  EXPECT_FALSE(worker.serve(encode_job(job, k.node), 1'000, node_id).empty());
  job.job_id = 2;
  job.sent_us = 5'100'000;
  EXPECT_TRUE(worker.serve(encode_job(job, k.node), 401'000, node_id).empty());
  EXPECT_EQ(worker.counts().expired, 1u);
  // Job 3 waited 200 ms: within its budget.
  job.job_id = 3;
  job.sent_us = 5'200'000;
  EXPECT_FALSE(worker.serve(encode_job(job, k.node), 401'000, node_id).empty());
  EXPECT_EQ(worker.counts().answered, 2u);
}

TEST(DetectorNode, RefusesAKeyDirectoryWithoutNodeKeysAndABadConfiguration) {
  protocol::Keyring robots_only;
  robots_only.add(kRobot, protocol::PeerRole::robot, protocol::generate_key());
  EXPECT_THROW(DetectorNode(node_config(), robots_only), std::invalid_argument);
  Keys k;
  DetectorNodeConfig no_servers = node_config();
  no_servers.servers.clear();
  EXPECT_THROW(DetectorNode(no_servers, k.ring), std::invalid_argument);
  DetectorNodeConfig pending = node_config();
  pending.max_pending_jobs = 0;
  EXPECT_THROW(DetectorNode(pending, k.ring), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::server::detect
