// The signed jobs and replies between relay nodes and detection workers: round trips, and every
// refusal (tampering, a key that is not a node's, truncation at every length, values out of range
// under a valid signature, seeded damage).
#include "server/detect/detect_job.hpp"
#include "server/detect/job_ages.hpp"

#include <sodium.h>

#include <cmath>
#include <cstring>
#include <random>

#include <gtest/gtest.h>

namespace fogbot::server::detect {
namespace {

constexpr std::uint32_t kNode = 2, kOtherNode = 3, kRobot = 10;

struct Keys {
  protocol::Key node = protocol::generate_key();
  protocol::Key other = protocol::generate_key();
  protocol::Key robot = protocol::generate_key();
  protocol::Keyring ring = [&] {
    protocol::Keyring r;
    r.add(kNode, protocol::PeerRole::server, node);
    r.add(kOtherNode, protocol::PeerRole::server, other);
    r.add(kRobot, protocol::PeerRole::robot, robot);
    return r;
  }();
};

vision::TagTrack track(int id) {
  vision::TagTrack t;
  t.last.id = id;
  t.last.corners_px = {cv::Point2f{1, 2}, cv::Point2f{3, 4}, cv::Point2f{5, 6}, cv::Point2f{7, 8}};
  t.last.centre_px = {4, 5};
  t.last.size_px = 33.5f;
  t.last.decision_margin = 71.25f;
  t.last.hamming = 1;
  t.last_capture_us = 123'456;
  t.velocity_pxps = {-3.5f, 9.25f};
  t.size_rate_pxps = 0.5f;
  t.has_velocity = true;
  t.missed_updates = 1;
  return t;
}

DetectJob job() {
  DetectJob j;
  j.node_id = kNode;
  j.job_id = 1'700'000'000'000'123;
  j.robot_id = kRobot;
  j.frame_id = 77;
  j.capture_us = 9'876'543;
  j.sent_us = 123'456'789;
  j.budget_us = 250'000;
  j.camera.k1 = -0.1;
  j.camera.p2 = 0.001;
  j.tracking.frame_size = {640, 480};
  j.tracking.frames_since_full = 4;
  j.tracking.next_band = 2;
  j.tracking.tracker.last_update_us = 9'000'000;
  j.tracking.tracker.tracks = {track(7), track(9)};
  j.jpeg = {0xFF, 0xD8, 1, 2, 3, 0xFF, 0xD9};
  return j;
}

DetectReply reply() {
  DetectReply r;
  r.node_id = kNode;
  r.job_id = 42;
  r.robot_id = kRobot;
  r.worker_id = 5;
  r.result.frame_id = 77;
  r.result.capture_us = 9'876'543;
  r.result.width_px = 640;
  r.result.height_px = 480;
  vision::TagDetection tag = track(7).last;
  tag.undistorted.corners_px = {cv::Point2f{1.5f, 2}, cv::Point2f{3, 4.5f}, cv::Point2f{5, 6}, cv::Point2f{7, 8}};
  tag.undistorted.centre_px = {4.25f, 5};
  tag.undistorted.size_px = 34;
  r.result.tags = {tag, tag};
  r.result.tags[1].id = 9;
  r.result.timings = vision::FrameTimings{1.5, 7.25, 9.0, 0, true, false, 2};
  r.tracking = job().tracking;
  return r;
}

void expect_same(const vision::TrackingState& a, const vision::TrackingState& b) {
  EXPECT_EQ(a.frame_size, b.frame_size);
  EXPECT_EQ(a.frames_since_full, b.frames_since_full);
  EXPECT_EQ(a.next_band, b.next_band);
  EXPECT_EQ(a.tracker.last_update_us, b.tracker.last_update_us);
  ASSERT_EQ(a.tracker.tracks.size(), b.tracker.tracks.size());
  for (std::size_t i = 0; i < a.tracker.tracks.size(); ++i) {
    const auto &x = a.tracker.tracks[i], &y = b.tracker.tracks[i];
    EXPECT_EQ(x.last.id, y.last.id);
    EXPECT_EQ(x.last.corners_px, y.last.corners_px);
    EXPECT_EQ(x.last_capture_us, y.last_capture_us);
    EXPECT_EQ(x.velocity_pxps, y.velocity_pxps);
    EXPECT_EQ(x.has_velocity, y.has_velocity);
    EXPECT_EQ(x.missed_updates, y.missed_updates);
  }
}

/// Signs bytes (the tag's place included at the end) again with `key`, as a node that signs
/// whatever it holds would.
void resign(std::vector<std::uint8_t>& bytes, const protocol::Key& key) {
  const std::size_t signed_len = bytes.size() - protocol::kTagBytes;
  crypto_auth(bytes.data() + signed_len, bytes.data(), signed_len, key.bytes.data());
}

TEST(DetectJob, RoundTripsWithItsFrameCameraAndSearchState) {
  Keys k;
  const auto bytes = encode_job(job(), k.node);
  // 7 preamble bytes; job_id 8, robot 4, frame 4, capture 8, sent 8, budget 8; camera 9 * 8 + 2 * 4 =
  // 80; the has_detector flag 1 (none here); search state 18 + 8 + 2 * 81 = 188; jpeg length 4 and
  // 7 bytes; tag 32.
  EXPECT_EQ(bytes.size(), 7u + 40 + 80 + 1 + 188 + 4 + 7 + 32);
  EXPECT_EQ(bytes[2], kJobVersion);
  const auto decoded = decode_job(bytes, k.ring);
  ASSERT_TRUE(decoded.ok()) << to_string(decoded.reject) << " " << decoded.field;
  const DetectJob& j = decoded.value;
  EXPECT_EQ(j.node_id, kNode);
  EXPECT_EQ(j.job_id, job().job_id);
  EXPECT_EQ(j.robot_id, kRobot);
  EXPECT_EQ(j.frame_id, 77u);
  EXPECT_EQ(j.capture_us, 9'876'543);
  EXPECT_EQ(j.sent_us, 123'456'789);
  EXPECT_EQ(j.budget_us, 250'000);
  EXPECT_EQ(j.camera, job().camera);
  EXPECT_EQ(j.jpeg, job().jpeg);
  expect_same(j.tracking, job().tracking);
}

TEST(DetectReply, RoundTripsWithItsTagsTimingsAndSearchState) {
  Keys k;
  const auto bytes = encode_reply(reply(), k.node);
  const auto decoded = decode_reply(bytes, k.ring);
  ASSERT_TRUE(decoded.ok()) << to_string(decoded.reject) << " " << decoded.field;
  const DetectReply& r = decoded.value;
  EXPECT_EQ(r.job_id, 42u);
  EXPECT_EQ(r.worker_id, 5u);
  EXPECT_EQ(r.status, DetectStatus::ok);
  ASSERT_EQ(r.result.tags.size(), 2u);
  EXPECT_EQ(r.result.tags[1].id, 9);
  EXPECT_EQ(r.result.tags[0].corners_px, reply().result.tags[0].corners_px);
  EXPECT_EQ(r.result.tags[0].undistorted.corners_px, reply().result.tags[0].undistorted.corners_px);
  EXPECT_EQ(r.result.tags[0].undistorted.size_px, 34.0f);
  EXPECT_EQ(r.result.tags[0].decision_margin, 71.25f);
  EXPECT_EQ(r.result.timings.detect_ms, 7.25);
  EXPECT_TRUE(r.result.timings.used_roi);
  EXPECT_EQ(r.result.timings.detector_calls, 2);
  expect_same(r.tracking, reply().tracking);
}

TEST(DetectJob, RefusesTamperingOtherKeysAndTheOtherKind) {
  Keys k;
  const auto good = encode_job(job(), k.node);
  auto tampered = good;
  tampered[40] ^= 1;
  EXPECT_EQ(decode_job(tampered, k.ring).reject, DetectReject::bad_tag);
  // Signed with another node's key than the one it names.
  EXPECT_EQ(decode_job(encode_job(job(), k.other), k.ring).reject, DetectReject::bad_tag);
  // A robot's key is not a node's: a robot cannot hand the workers frames.
  DetectJob from_robot = job();
  from_robot.node_id = kRobot;
  EXPECT_EQ(decode_job(encode_job(from_robot, k.robot), k.ring).reject, DetectReject::unknown_sender);
  DetectJob unknown = job();
  unknown.node_id = 99;
  EXPECT_EQ(decode_job(encode_job(unknown, k.node), k.ring).reject, DetectReject::unknown_sender);
  // A reply is not a job, and a job is not a reply.
  EXPECT_EQ(decode_job(encode_reply(reply(), k.node), k.ring).reject, DetectReject::bad_magic);
  EXPECT_EQ(decode_reply(good, k.ring).reject, DetectReject::bad_magic);
  auto version = good;
  version[2] = 9;
  resign(version, k.node);
  EXPECT_EQ(decode_job(version, k.ring).reject, DetectReject::bad_version);
}

TEST(DetectJob, EveryTruncationIsRefused) {
  Keys k;
  const auto good = encode_job(job(), k.node);
  const auto good_reply = encode_reply(reply(), k.node);
  for (std::size_t n = 0; n < good.size(); ++n) {
    EXPECT_FALSE(decode_job(std::span(good).first(n), k.ring).ok()) << n;
    // Cut, and signed again by a node: the fields' reader refuses it.
    if (n < 7 + protocol::kTagBytes) continue;
    std::vector<std::uint8_t> cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
    resign(cut, k.node);
    const auto decoded = decode_job(cut, k.ring);
    EXPECT_FALSE(decoded.ok()) << n;
  }
  for (std::size_t n = 7 + protocol::kTagBytes; n < good_reply.size(); ++n) {
    std::vector<std::uint8_t> cut(good_reply.begin(), good_reply.begin() + static_cast<std::ptrdiff_t>(n));
    resign(cut, k.node);
    EXPECT_EQ(decode_reply(cut, k.ring).reject, DetectReject::truncated) << n;
  }
}

/// Settings unlike the defaults in every field a job carries.
vision::DetectorConfig node_settings() {
  vision::DetectorConfig d;
  d.quad_decimate = 3.0f;
  d.refine_edges = false;
  d.decode_sharpening = 0.5;
  d.quad_sigma = 0.8f;
  d.max_hamming = 1;
  d.use_roi = false;
  d.roi_decimate = 2.0f;
  d.roi_decimate_above_px = 80.0f;
  d.roi_margin_fraction = 0.4f;
  d.roi_min_margin_px = 20;
  d.full_search_every_frames = 9;
  d.track_max_age_us = 400'000;
  d.track_max_missed_frames = 3;
  d.track_max_jump_sizes = 1.5f;
  d.acquire_bands = 4;
  d.acquire_band_overlap_px = 40;
  d.max_tags_per_frame = 5;
  return d;
}

TEST(DetectJob, CarriesTheNodesDetectorSettings) {
  Keys k;
  DetectJob with = job();
  with.detector = node_settings();
  with.detector->threads = 7;  // the node's own: not carried
  const auto bytes = encode_job(with, k.node);
  // The settings: f32 decimate, flag, f64 sharpening, f32 sigma, i32 hamming, flag, 3 f32 ROI, i32
  // margin, i32 every, i64 age, i32 missed, f32 jump, i32 bands, i32 overlap, u8 tags: 67 bytes.
  EXPECT_EQ(bytes.size(), 7u + 40 + 80 + 1 + 67 + 188 + 4 + 7 + 32);
  const auto decoded = decode_job(bytes, k.ring);
  ASSERT_TRUE(decoded.ok()) << to_string(decoded.reject) << " " << decoded.field;
  ASSERT_TRUE(decoded.value.detector.has_value());
  EXPECT_TRUE(same_job_settings(*decoded.value.detector, node_settings()));
  EXPECT_FALSE(same_job_settings(*decoded.value.detector, vision::DetectorConfig{}));
  EXPECT_EQ(decoded.value.detector->threads, 1);  // the default: a worker keeps its own
  EXPECT_EQ(decoded.value.jpeg, with.jpeg);
  expect_same(decoded.value.tracking, with.tracking);
  // A worker's configuration takes the settings and keeps its threads and input bounds.
  vision::DetectorConfig worker;
  worker.threads = 4;
  worker.max_jpeg_bytes = 1000;
  const vision::DetectorConfig used = with_job_settings(worker, *decoded.value.detector);
  EXPECT_TRUE(same_job_settings(used, node_settings()));
  EXPECT_EQ(used.threads, 4);
  EXPECT_EQ(used.max_jpeg_bytes, 1000u);
}

TEST(DetectJob, AVersion1JobFromAnOlderNodeIsStillRead) {
  Keys k;
  DetectJob with = job();
  with.detector = node_settings();
  const auto old = encode_job(with, k.node, 1);
  EXPECT_EQ(old.size(), 7u + 40 + 80 + 188 + 4 + 7 + 32);  // no flag, no settings
  EXPECT_EQ(old[2], 1);
  const auto decoded = decode_job(old, k.ring);
  ASSERT_TRUE(decoded.ok()) << to_string(decoded.reject) << " " << decoded.field;
  EXPECT_FALSE(decoded.value.detector.has_value());
  EXPECT_EQ(decoded.value.frame_id, with.frame_id);
  EXPECT_EQ(decoded.value.jpeg, with.jpeg);
  expect_same(decoded.value.tracking, with.tracking);
  EXPECT_TRUE(encode_job(with, k.node, 3).empty());  // no such version to write
  auto future = encode_job(with, k.node);
  future[2] = 3;
  resign(future, k.node);
  EXPECT_EQ(decode_job(future, k.ring).reject, DetectReject::bad_version);
  // Replies stay at version 1: a version 2 reply is refused.
  auto reply_bytes = encode_reply(reply(), k.node);
  EXPECT_EQ(reply_bytes[2], kReplyVersion);
  reply_bytes[2] = 2;
  resign(reply_bytes, k.node);
  EXPECT_EQ(decode_reply(reply_bytes, k.ring).reject, DetectReject::bad_version);
}

TEST(DetectJob, SettingsTheDetectorRefusesAreRefusedEvenWhenSigned) {
  Keys k;
  DetectJob bad = job();
  bad.detector = node_settings();
  bad.detector->quad_decimate = 9.0f;  // 1 .. 8
  auto r = decode_job(encode_job(bad, k.node), k.ring);
  EXPECT_EQ(r.reject, DetectReject::bad_value);
  EXPECT_STREQ(r.field, "job.detector");
  bad.detector = node_settings();
  bad.detector->max_hamming = 3;  // 0 .. 2, checked as it is read
  r = decode_job(encode_job(bad, k.node), k.ring);
  EXPECT_EQ(r.reject, DetectReject::bad_value);
  EXPECT_STREQ(r.field, "job.detector.max_hamming");
  bad.detector = node_settings();
  bad.detector->decode_sharpening = std::nan("");
  r = decode_job(encode_job(bad, k.node), k.ring);
  EXPECT_EQ(r.reject, DetectReject::bad_value);
  EXPECT_STREQ(r.field, "job.detector.decode_sharpening");
}

TEST(DetectJob, ValuesOutOfRangeAreRefusedByFieldEvenWhenSigned) {
  Keys k;
  DetectJob nan_camera = job();
  nan_camera.camera.fx_px = std::nan("");
  auto r = decode_job(encode_job(nan_camera, k.node), k.ring);
  EXPECT_EQ(r.reject, DetectReject::bad_value);
  EXPECT_STREQ(r.field, "camera.fx_px");

  DetectJob many_tracks = job();
  many_tracks.tracking.tracker.tracks.assign(vision::kMaxRoiTracks + 1, track(1));
  EXPECT_TRUE(encode_job(many_tracks, k.node).empty());  // beyond its capacity: not written

  // A JPEG length that disagrees with the bytes that follow, signed.
  auto bytes = encode_job(job(), k.node);
  const std::size_t length_at = bytes.size() - protocol::kTagBytes - job().jpeg.size() - 4;
  bytes[length_at] = 6;  // 7 bytes follow
  resign(bytes, k.node);
  r = decode_job(bytes, k.ring);
  EXPECT_EQ(r.reject, DetectReject::bad_value);
  EXPECT_STREQ(r.field, "job.jpeg_bytes");
  bytes[length_at] = 8;
  resign(bytes, k.node);
  EXPECT_EQ(decode_job(bytes, k.ring).reject, DetectReject::truncated);

  DetectReply bad_status = reply();
  auto reply_bytes = encode_reply(bad_status, k.node);
  reply_bytes[7 + 16] = 3;  // reply.status, after job_id, robot_id and worker_id: beyond bad_camera
  resign(reply_bytes, k.node);
  const auto rr = decode_reply(reply_bytes, k.ring);
  EXPECT_EQ(rr.reject, DetectReject::bad_value);
  EXPECT_STREQ(rr.field, "reply.status");

  auto trailing = encode_reply(reply(), k.node);
  trailing.insert(trailing.end() - static_cast<std::ptrdiff_t>(protocol::kTagBytes), std::uint8_t{0});
  resign(trailing, k.node);
  const auto tr = decode_reply(trailing, k.ring);
  EXPECT_EQ(tr.reject, DetectReject::bad_value);
  EXPECT_STREQ(tr.field, "reply.trailing_bytes");
}

TEST(DetectJob, SeededDamageNeverDecodesWrongly) {
  // 3,000 damaged copies (1 to 8 bytes changed, or cut): unsigned, each must be refused; signed
  // again, each must decode to a value in range or be refused, never crash or read out of bounds.
  Keys k;
  const auto good_job = encode_job(job(), k.node);
  const auto good_reply = encode_reply(reply(), k.node);
  std::mt19937_64 rng(15);
  int refused_unsigned = 0;
  for (int i = 0; i < 3000; ++i) {
    const bool is_job = i % 2 == 0;
    auto bytes = is_job ? good_job : good_reply;
    const int changes = 1 + static_cast<int>(rng() % 8);
    for (int c = 0; c < changes; ++c) bytes[rng() % (bytes.size() - protocol::kTagBytes)] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    if (rng() % 4 == 0) bytes.resize(protocol::kTagBytes + rng() % (bytes.size() - protocol::kTagBytes));
    refused_unsigned += is_job ? !decode_job(bytes, k.ring).ok() : !decode_reply(bytes, k.ring).ok();
    if (bytes.size() < protocol::kTagBytes) continue;
    resign(bytes, k.node);
    if (is_job) {
      const auto d = decode_job(bytes, k.ring);
      if (d.ok()) {
        EXPECT_LE(d.value.tracking.tracker.tracks.size(), vision::kMaxRoiTracks);
      }
    } else {
      const auto d = decode_reply(bytes, k.ring);
      if (d.ok()) {
        EXPECT_LE(d.value.result.tags.size(), kMaxReplyTags);
      }
    }
  }
  EXPECT_EQ(refused_unsigned, 3000);
}

TEST(JobAges, AreMeasuredBeyondTheQuickestJobOfTheLastWindows) {
  JobAges ages(30'000'000);
  // The node's clock is 1 h ahead: differences near -3.6e9 us. The first job is the quickest: 0.
  constexpr std::int64_t kAhead = 3'600'000'000;
  EXPECT_EQ(ages.age_us(1, kAhead + 0, 1'000), 0);
  EXPECT_EQ(ages.age_us(1, kAhead + 100'000, 181'000), 80'000);  // 80 ms slower than the first
  EXPECT_EQ(ages.age_us(1, kAhead + 200'000, 200'500), 0);       // 500 us quicker: the new smallest
  EXPECT_EQ(ages.age_us(2, 0, 7), 0);                            // another node: its own
  // 31 s later a new window starts; the previous window's smallest still counts in it.
  EXPECT_EQ(ages.age_us(1, kAhead + 31'000'000, 31'001'000), 500);
  // The clocks drift 2 ms apart: in the next window the jobs look 2 ms old (the previous window's
  // smallest, 1000 us, still counts), and a window later the drift is followed (age 0).
  EXPECT_EQ(ages.age_us(1, kAhead + 62'000'000, 62'003'000), 2'000);
  EXPECT_EQ(ages.age_us(1, kAhead + 93'000'000, 93'003'000), 0);
}

TEST(DetectSubjects, AreFixedSoThatAWorkerNeedsNoConfiguration) {
  EXPECT_EQ(jobs_subject("fogbot"), "fogbot.detect.jobs");
  EXPECT_EQ(workers_queue_group("fogbot"), "fogbot-detectors");
  EXPECT_EQ(reply_subject("fleet2", 3), "fleet2.detect.reply.3");
}

}  // namespace
}  // namespace fogbot::server::detect
