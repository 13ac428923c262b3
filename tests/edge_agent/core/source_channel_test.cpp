#include "edge_agent/core/source_channel.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "tests/edge_agent/core/harness.hpp"

namespace fogbot::edge {
namespace {

using test::drive;

EdgeConfig fixed_config() {
  EdgeConfig config;
  config.mode = LivenessMode::fixed;
  return config;
}

TEST(SourceChannel, FirstPacketTurnsOnWindowTurnsOff) {
  SourceChannel channel(Source::teleop, fixed_config());
  const auto result = channel.on_drive(drive(Source::teleop, 1, 0, 0.3F), 1000, false);
  EXPECT_EQ(result.verdict, DriveVerdict::accepted);
  EXPECT_TRUE(result.switched_on);
  // Arrived at 1 ms, window 250 ms: on until 251 ms exclusive.
  EXPECT_FALSE(channel.expire(250999));
  EXPECT_TRUE(channel.on());
  EXPECT_TRUE(channel.expire(251000));
  EXPECT_FALSE(channel.on());
  EXPECT_FALSE(channel.expire(300000));  // reported once
}

TEST(SourceChannel, DuplicateDoesNotProlong) {
  SourceChannel channel(Source::teleop, fixed_config());
  channel.on_drive(drive(Source::teleop, 1, 0, 0.3F), 0, false);
  // The duplicate copy arrives 200 ms later: it must not move the 250 ms deadline.
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 1, 0, 0.3F), 200000, false).verdict,
            DriveVerdict::duplicated);
  EXPECT_EQ(channel.deadline_us(), 250000);
  EXPECT_EQ(channel.status().duplicated, 1U);
}

TEST(SourceChannel, ReorderedOlderNeverOverridesNewer) {
  SourceChannel channel(Source::teleop, fixed_config());
  channel.on_drive(drive(Source::teleop, 1, 0, 0.1F), 1000, false);
  channel.on_drive(drive(Source::teleop, 3, 40000, 0.3F), 41000, false);  // seq 2 missing: lost 1
  EXPECT_EQ(channel.status().lost, 1U);
  const auto late = channel.on_drive(drive(Source::teleop, 2, 20000, -0.5F), 60000, false);
  EXPECT_EQ(late.verdict, DriveVerdict::reordered);
  EXPECT_FLOAT_EQ(channel.latest().linear_mps, 0.3F);  // still seq 3's command
  EXPECT_EQ(channel.deadline_us(), 41000 + 250000);   // not prolonged by the late packet
  EXPECT_EQ(channel.status().reordered, 1U);
  EXPECT_EQ(channel.status().lost, 0U);  // the gap was filled (late, not lost)
}

TEST(SourceChannel, StaleCommandDroppedAndCounted) {
  SourceChannel channel(Source::teleop, fixed_config());
  // Sent at 0 with TTL 100 ms, arriving at 100.001 ms: age 100001 us > 100000 us.
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 1, 0, 0.3F, true, 100), 100001, false).verdict,
            DriveVerdict::stale);
  EXPECT_FALSE(channel.on());
  // Exactly at the TTL it is still fresh enough: age 100000 us is not > 100000 us.
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 2, 0, 0.3F, true, 100), 100000, false).verdict,
            DriveVerdict::accepted);
  EXPECT_EQ(channel.status().stale, 1U);
}

TEST(SourceChannel, ExtremeSendTimesAreStaleOrInvalidWithoutOverflow) {
  SourceChannel channel(Source::teleop, fixed_config());
  // INT64_MIN is 2^63 us in the past: stale (no age subtraction that could overflow).
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 1, INT64_MIN, 0.3F), 1000000, false).verdict,
            DriveVerdict::stale);
  // INT64_MAX is far in the future: invalid.
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 2, INT64_MAX, 0.3F), 1000000, false).verdict,
            DriveVerdict::invalid);
  EXPECT_FALSE(channel.on());
}

TEST(SourceChannel, InvalidPacketsNeverTouchSequence) {
  SourceChannel channel(Source::teleop, fixed_config());
  DriveCommand nan_command = drive(Source::teleop, 1000000, 0, 0.3F);
  nan_command.linear_mps = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(channel.on_drive(nan_command, 0, false).verdict, DriveVerdict::invalid);
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 2, 0, 0.3F, true, 0), 0, false).verdict,
            DriveVerdict::invalid);  // ttl 0
  // Sent 60 ms in the future, over max_future_us 50 ms.
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 3, 60001, 0.3F), 1, false).verdict,
            DriveVerdict::invalid);
  EXPECT_EQ(channel.on_drive(drive(Source::pickup, 4, 0, 0.3F), 0, false).verdict,
            DriveVerdict::invalid);  // wrong source
  // The garbage seq 1000000 was not recorded, so seq 5 is fresh.
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 5, 0, 0.3F), 0, false).verdict,
            DriveVerdict::accepted);
  EXPECT_EQ(channel.status().invalid, 4U);
  EXPECT_EQ(channel.status().received, 5U);
}

TEST(SourceChannel, StopActsOnceAndFencesOlderDrives) {
  SourceChannel channel(Source::teleop, fixed_config());
  channel.on_drive(drive(Source::teleop, 9, 0, 0.3F), 0, false);
  EXPECT_TRUE(channel.on_stop(11));   // first copy acts
  EXPECT_FALSE(channel.on());
  EXPECT_FALSE(channel.on_stop(11));  // second copy: no-op
  // Drive 10 was delayed behind the stop: the stop took seq 11, so 10 is older than the newest.
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 10, 0, 0.3F), 1000, false).verdict,
            DriveVerdict::reordered);
  EXPECT_FALSE(channel.on());
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 12, 2000, 0.3F), 2000, false).verdict,
            DriveVerdict::accepted);
  EXPECT_TRUE(channel.on());
  EXPECT_FALSE(channel.on_stop(11));  // an old stop copy does not stop newer motion
  EXPECT_TRUE(channel.on());
  EXPECT_EQ(channel.status().lost, 0U);  // stop seq 11 filled the gap between drives 10 and 12
}

TEST(SourceChannel, FenceRefusesCommandsSentBefore) {
  SourceChannel channel(Source::teleop, fixed_config());
  channel.fence(100000);
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 1, 100000, 0.3F), 120000, false).verdict,
            DriveVerdict::fenced);  // sent exactly at the fence: not newer
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 2, 100001, 0.3F), 120000, false).verdict,
            DriveVerdict::accepted);
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 3, 110000, 0.3F), 120000, true).verdict,
            DriveVerdict::fenced);  // blocked (e-stop or link down)
  EXPECT_EQ(channel.status().fenced, 2U);
}

TEST(SourceChannel, DeadmanOffSwitchesOff) {
  SourceChannel channel(Source::teleop, fixed_config());
  channel.on_drive(drive(Source::teleop, 1, 0, 0.3F), 0, false);
  const auto result = channel.on_drive(drive(Source::teleop, 2, 20000, 0.3F, false), 20000, false);
  EXPECT_EQ(result.verdict, DriveVerdict::accepted);
  EXPECT_TRUE(result.deadman_released);
  EXPECT_FALSE(channel.on());
}

TEST(SourceChannel, LatePacketAfterDeadlineReportsExpiry) {
  SourceChannel channel(Source::teleop, fixed_config());
  channel.on_drive(drive(Source::teleop, 1, 0, 0.3F), 0, false);
  // Next packet at 252 ms, before any tick ran: the window had expired at 250 ms.
  const auto result = channel.on_drive(drive(Source::teleop, 2, 252000, 0.3F), 252000, false);
  EXPECT_TRUE(result.expired);
  EXPECT_TRUE(result.switched_on);
}

// The fixed window counted from the send time (the stop bench's send-time oracle through the core):
// a packet sent at 100 ms that arrives at 130 ms is on until 100 + 250 = 350 ms, not 380 ms; an older
// copy arriving later moves nothing; a packet stamped 40 ms in the future (within max_future_us) ends
// no later than 250 ms after its arrival.
TEST(SourceChannel, FixedWindowFromTheSendTimeNeverEndsLaterThanFromTheArrival) {
  EdgeConfig config = fixed_config();
  config.fixed_from_send_time = true;
  SourceChannel channel(Source::teleop, config);
  ASSERT_EQ(channel.on_drive(drive(Source::teleop, 1, 100000, 0.3F), 130000, false).verdict, DriveVerdict::accepted);
  EXPECT_EQ(channel.deadline_us(), 350000);
  EXPECT_FALSE(channel.expire(349999));
  EXPECT_EQ(channel.on_drive(drive(Source::teleop, 1, 100000, 0.3F), 340000, false).verdict, DriveVerdict::duplicated);
  EXPECT_EQ(channel.deadline_us(), 350000);
  EXPECT_TRUE(channel.expire(350000));
  // Sent "at" 440 ms, arrived at 400 ms: 400 + 250 = 650 ms, not 690 ms.
  ASSERT_EQ(channel.on_drive(drive(Source::teleop, 2, 440000, 0.3F), 400000, false).verdict, DriveVerdict::accepted);
  EXPECT_EQ(channel.deadline_us(), 650000);
  // Without the flag the same packet counts from its arrival.
  SourceChannel from_arrival(Source::teleop, fixed_config());
  from_arrival.on_drive(drive(Source::teleop, 1, 100000, 0.3F), 130000, false);
  EXPECT_EQ(from_arrival.deadline_us(), 380000);
}

// Adaptive mode counts the deadline from the send time: after a clean 50 Hz run (delay 1 ms, prior
// off) the send window W is one period plus a margin (~21 ms). A packet 14 ms late (arrival 15 ms
// after its send time) does not buy a fresh window from its arrival: its deadline is still s + W, and
// the duplicate of it that arrives later moves nothing.
TEST(SourceChannel, AdaptiveDeadlineCountsFromTheSendTime) {
  EdgeConfig config;
  config.adaptive.prior_burst_start = 0.0;
  SourceChannel channel(Source::teleop, config);
  uint64_t seq = 0;
  // 279 packets, so that the late one (the 280th) falls between two refreshes of the send window
  // (every packet while the delay's memory fills, up to packet 255; then every 16th: 271, 287).
  for (int64_t sent = 0; sent < 5580000; sent += 20000) {
    channel.on_drive(drive(Source::teleop, ++seq, sent, 0.3F), sent + 1000, false);
  }
  const int64_t s = 5580000;
  ASSERT_EQ(channel.on_drive(drive(Source::teleop, ++seq, s, 0.3F), s + 15000, false).verdict,
            DriveVerdict::accepted);
  const int64_t deadline = channel.deadline_us();
  EXPECT_GT(deadline, s + 20000);
  EXPECT_LT(deadline, s + 23000);
  // The window after the mean delay (1 ms, moved by 14 ms / 256 by the late packet: 1.055 ms).
  EXPECT_NEAR(static_cast<double>(channel.status().window_us), static_cast<double>(deadline - s - 1055), 2.0);
  channel.on_drive(drive(Source::teleop, seq, s, 0.3F), s + 19000, false);  // its duplicate
  EXPECT_EQ(channel.deadline_us(), deadline);
}

}  // namespace
}  // namespace fogbot::edge
