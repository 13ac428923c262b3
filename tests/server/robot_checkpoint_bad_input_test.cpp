// The pickup checkpoint's decoder on untrusted bytes: every truncation, a bad version, trailing bytes
// and values out of range are refused with the reason and the field; random damage never crashes and
// either decodes to a checkpoint that encodes, decodes and restores again, or is refused.
#include "server/robot_checkpoint.hpp"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "tests/server/checkpoint_scenarios.hpp"

#ifndef FOGBOT_SOURCE_DIR
#error "FOGBOT_SOURCE_DIR must be defined"
#endif

namespace fogbot::server {
namespace {

using namespace testing;

CheckpointDecode decode(const std::vector<std::uint8_t>& bytes) { return decode_checkpoint(bytes); }

/// The checkpoint with one change, encoded (the writer writes whatever it is given).
template <class Change>
std::vector<std::uint8_t> encoded_with(Change change) {
  RobotCheckpoint c = largest_checkpoint();
  change(c);
  return encode_checkpoint(c);
}

void expect_refused(const std::vector<std::uint8_t>& bytes, CheckpointError error, const std::string& field) {
  const CheckpointDecode d = decode(bytes);
  EXPECT_EQ(d.error, error) << field << ": " << to_string(d.error) << " at " << d.field;
  EXPECT_EQ(std::string(d.field), field);
  EXPECT_FALSE(d.checkpoint.has_value());
}

TEST(RobotCheckpointBadInput, EveryTruncationIsRefused) {
  // The largest checkpoint has every optional part, so every field is cut somewhere; and a pickup's
  // own checkpoint. Length 0 has no version byte; every other length ends inside a field.
  SessionRig rig;
  rig.start();
  for (int k = 0; k < 5; ++k) rig.tick(600, 239.5, 96);
  for (const std::vector<std::uint8_t>& whole :
       {encode_checkpoint(largest_checkpoint()), encode_checkpoint(checkpoint_of(rig))}) {
    ASSERT_EQ(decode(whole).error, CheckpointError::none);
    for (std::size_t n = 0; n < whole.size(); ++n) {
      const CheckpointDecode d = decode_checkpoint(std::span<const std::uint8_t>(whole.data(), n));
      ASSERT_EQ(d.error, CheckpointError::truncated) << n << " of " << whole.size() << ": " << d.field;
      ASSERT_FALSE(d.checkpoint.has_value());
    }
  }
}

TEST(RobotCheckpointBadInput, VersionAndTrailingBytesAreRefused) {
  std::vector<std::uint8_t> bytes = encode_checkpoint(largest_checkpoint());
  EXPECT_EQ(bytes[0], kCheckpointVersion);
  bytes.push_back(0);
  expect_refused(bytes, CheckpointError::trailing_bytes, "end");
  bytes.pop_back();
  for (const std::uint8_t version : {std::uint8_t{0}, std::uint8_t{1}, std::uint8_t{255}}) {
    bytes[0] = version;
    expect_refused(bytes, CheckpointError::bad_version, "version");
  }
  expect_refused({}, CheckpointError::truncated, "version");
}

TEST(RobotCheckpointBadInput, ValuesOutOfRangeAreRefusedByField) {
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  constexpr double inf = std::numeric_limits<double>::infinity();
  using ibvs::Phase;
  using ibvs::Reason;
  using ibvs::TagSearch;
  // Enumerations beyond their last name.
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.controller.phase = static_cast<Phase>(8); }),
                 CheckpointError::bad_value, "controller.phase");
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.last_phase = static_cast<Phase>(200); }),
                 CheckpointError::bad_value, "session.last_phase");
  expect_refused(
      encoded_with([](RobotCheckpoint& c) { c.pickup.controller.status.reason_code = static_cast<Reason>(22); }),
      CheckpointError::bad_value, "status.reason_code");
  expect_refused(encoded_with([](RobotCheckpoint& c) {
                   c.pickup.final_status->status.phase = static_cast<protocol::PickupPhase>(8);
                 }),
                 CheckpointError::bad_value, "final.phase");
  expect_refused(encoded_with([](RobotCheckpoint& c) {
                   std::get<TagSearch::Sweeping>(c.pickup.controller.search).leg = static_cast<TagSearch::Leg>(3);
                 }),
                 CheckpointError::bad_value, "search.leg");
  // Not finite where a value must be, and not a value of its kind.
  expect_refused(encoded_with([&](RobotCheckpoint& c) { c.pickup.controller.status.size_px = nan; }),
                 CheckpointError::bad_value, "status.size_px");
  expect_refused(encoded_with([&](RobotCheckpoint& c) { c.pickup.controller.estimator.history.samples[5].odom_y_m = inf; }),
                 CheckpointError::bad_value, "history.odom_y_m");
  expect_refused(encoded_with([&](RobotCheckpoint& c) { c.pickup.controller.estimator.tracker.axes[2].covariance(1, 1) = -1; }),
                 CheckpointError::bad_value, "tracker.covariance");
  expect_refused(encoded_with([&](RobotCheckpoint& c) { c.roi.tracker.tracks[3].velocity_pxps.y = static_cast<float>(nan); }),
                 CheckpointError::bad_value, "roi.track.velocity_pxps");
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.controller.pending[0].size_px = 0; }),  // visible
                 CheckpointError::bad_value, "features.size_px");
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.controller.estimator.last_sighting.visible = false; }),
                 CheckpointError::bad_value, "estimator.last_sighting.visible");
  expect_refused(encoded_with([](RobotCheckpoint& c) {
                   std::get<TagSearch::Sweeping>(c.pickup.controller.search).search.first_side = 0.5;
                 }),
                 CheckpointError::bad_value, "search.first_side");
  // An invisible frame's values are never read: any bits are taken.
  {
    const auto bytes = encoded_with([&](RobotCheckpoint& c) { c.pickup.controller.pending[1].centre_x_px = nan; });
    EXPECT_EQ(decode(bytes).error, CheckpointError::none);
  }
  // Times beyond +-2^60 us, and odometry not in increasing time.
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.started_us = checkpoint::kMaxTimeUs + 1; }),
                 CheckpointError::bad_value, "session.started_us");
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.controller.start_us = INT64_MIN; }),
                 CheckpointError::bad_value, "controller.start_us");
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.controller.lost_since_us = INT64_MIN + 1; }),
                 CheckpointError::bad_value, "controller.lost_since_us");
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.controller.rtt_us = -1; }),
                 CheckpointError::bad_value, "controller.rtt_us");
  expect_refused(encoded_with([](RobotCheckpoint& c) {
                   auto& h = c.pickup.controller.estimator.history;
                   h.samples[9].time_us = h.samples[8].time_us;
                 }),
                 CheckpointError::bad_value, "history.time_us");
  // Counts and sequence numbers out of range.
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.arm_seq = std::uint64_t{1} << 32; }),
                 CheckpointError::bad_value, "session.arm_seq");
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.controller.law.dwell_count = -1; }),
                 CheckpointError::bad_value, "law.dwell_count");
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.pickup.controller.estimator.tracker.axes[0].updates = 0; }),
                 CheckpointError::bad_value, "tracker.updates");
  expect_refused(encoded_with([](RobotCheckpoint& c) { c.roi.frame_size.width = -1; }), CheckpointError::bad_value,
                 "roi.frame_width_px");
}

TEST(RobotCheckpointBadInput, FlagsOtherThanZeroOrOneAndCountsBeyondCapacityAreRefused) {
  // A checkpoint without ROI tracks ends with the ROI's has_last_update (1), last_update_us (8) and
  // track count (1): the last byte is the count, the tenth from the end the flag.
  RobotCheckpoint c = largest_checkpoint();
  c.roi.tracker.tracks.clear();
  const std::vector<std::uint8_t> bytes = encode_checkpoint(c);
  ASSERT_EQ(decode(bytes).error, CheckpointError::none);
  std::vector<std::uint8_t> bad = bytes;
  bad.back() = static_cast<std::uint8_t>(vision::kMaxRoiTracks + 1);
  expect_refused(bad, CheckpointError::too_many, "roi.track_count");
  bad.back() = 1;  // one track announced, none there
  expect_refused(bad, CheckpointError::truncated, "roi.track.id");
  bad = bytes;
  bad[bad.size() - 10] = 2;
  expect_refused(bad, CheckpointError::bad_value, "roi.has_last_update");
}

// Seeded damage: 1 to 4 bytes of a valid checkpoint replaced, or the checkpoint cut and damaged, or
// random bytes behind a valid version byte. Nothing may crash (the sanitizer build checks memory as
// well); a checkpoint that decodes must encode and decode again, and restore into a session that
// steps without crashing.
TEST(RobotCheckpointBadInput, RandomDamageNeverCrashesAndIsRefusedOrValid) {
  SessionRig rig;
  rig.start();
  for (int k = 0; k < 5; ++k) rig.tick(600, 239.5, 96);
  rig.frame(590, 239.5, 98);
  const std::vector<std::vector<std::uint8_t>> valid = {encode_checkpoint(largest_checkpoint()),
                                                        encode_checkpoint(checkpoint_of(rig))};
  std::mt19937_64 random(20240611);
  int decoded = 0, refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<std::uint8_t> bytes = valid[static_cast<std::size_t>(trial) % valid.size()];
    std::uniform_int_distribution<std::size_t> position(0, bytes.size() - 1);
    std::uniform_int_distribution<int> byte(0, 255);
    const int kind = trial % 3;
    if (kind == 2) {
      bytes.resize(std::uniform_int_distribution<std::size_t>(1, 600)(random));
      for (std::size_t i = 1; i < bytes.size(); ++i) bytes[i] = static_cast<std::uint8_t>(byte(random));
      bytes[0] = kCheckpointVersion;
    } else {
      if (kind == 1) bytes.resize(position(random) + 1);
      const int flips = 1 + trial % 4;
      for (int f = 0; f < flips && !bytes.empty(); ++f) {
        bytes[position(random) % bytes.size()] = static_cast<std::uint8_t>(byte(random));
      }
    }
    const CheckpointDecode d = decode(bytes);
    if (!d.checkpoint) {
      EXPECT_NE(d.error, CheckpointError::none);
      EXPECT_NE(std::string(d.field), "");
      ++refused;
      continue;
    }
    ++decoded;
    EXPECT_EQ(d.error, CheckpointError::none);
    const CheckpointDecode again = decode(encode_checkpoint(*d.checkpoint));
    ASSERT_EQ(again.error, CheckpointError::none) << again.field;
    SessionRig restored_rig;
    restored_rig.session.restore(d.checkpoint->pickup);
    for (int k = 0; k < 3; ++k) restored_rig.tick(320, 240, 100);
  }
  // Both outcomes happen: damage in a value's low bits decodes, damage in a flag, count or
  // enumeration is refused.
  EXPECT_GT(decoded, 100);
  EXPECT_GT(refused, 100);
}

// The fuzz target's seeds (server/fuzz/corpus/) are checkpoints of this layout: an idle session, the
// largest checkpoint, and one of each scenario's state (every phase and search state). After a
// change of the layout, FOGBOT_WRITE_FUZZ_SEEDS=1 writes them afresh.
TEST(RobotCheckpointFuzzSeeds, AreCheckpointsOfThisLayout) {
  std::vector<std::vector<std::uint8_t>> seeds = {encode_checkpoint(checkpoint_of(SessionRig{})),
                                                  encode_checkpoint(largest_checkpoint())};
  for (const CheckpointScenario& s : checkpoint_scenarios()) {
    SessionRig rig(s.config);
    s.reach(rig);
    seeds.push_back(encode_checkpoint(checkpoint_of(rig)));
  }
  const std::string dir = std::string(FOGBOT_SOURCE_DIR) + "/server/fuzz/corpus/";
  const bool write = std::getenv("FOGBOT_WRITE_FUZZ_SEEDS") != nullptr;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    const std::string path = dir + "checkpoint_" + std::to_string(i);
    if (write) {
      std::ofstream out(path, std::ios::binary);
      out.write(reinterpret_cast<const char*>(seeds[i].data()), static_cast<std::streamsize>(seeds[i].size()));
    }
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in.good()) << path;
    const std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const CheckpointDecode d = decode(bytes);
    EXPECT_EQ(d.error, CheckpointError::none) << path << ": " << to_string(d.error) << " at " << d.field
                                              << " (FOGBOT_WRITE_FUZZ_SEEDS=1 writes the seeds afresh)";
  }
}

}  // namespace
}  // namespace fogbot::server
