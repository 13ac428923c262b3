#include <gtest/gtest.h>

#include "console/core/link_stats.hpp"

namespace fogbot::console {
namespace {

TEST(LinkStats, MedianAndP99OverTheWindow) {
  // RTTs 1..100 ms: median (50 + 51) / 2 = 50.5 ms, nearest-rank p99 = 99 ms.
  LinkStats stats;
  for (int i = 1; i <= 100; ++i) stats.on_rtt(i * 1000);
  const auto s = stats.snapshot(0);
  EXPECT_EQ(s.rtt_samples, 100U);
  EXPECT_DOUBLE_EQ(s.rtt_median_ms, 50.5);
  EXPECT_DOUBLE_EQ(s.rtt_p99_ms, 99.0);
}

TEST(LinkStats, WindowIsBounded) {
  // Window of 4: after 1, 2, 3, 4, 100, 100 ms only 3, 4, 100, 100 remain: median 52 ms.
  LinkStatsConfig config;
  config.rtt_window = 4;
  LinkStats stats(config);
  for (int ms : {1, 2, 3, 4, 100, 100}) stats.on_rtt(ms * 1000);
  const auto s = stats.snapshot(0);
  EXPECT_EQ(s.rtt_samples, 4U);
  EXPECT_DOUBLE_EQ(s.rtt_median_ms, 52.0);
  EXPECT_DOUBLE_EQ(s.rtt_p99_ms, 100.0);
}

TEST(LinkStats, JitterIsRfc3550Smoothed) {
  // RTTs 10, 20 ms: |D| = 10 ms, J = 0 + (10 - 0) / 16 = 0.625 ms. A third sample of 20 ms:
  // J = 0.625 + (0 - 0.625) / 16 = 0.5859375 ms.
  LinkStats stats;
  stats.on_rtt(10'000);
  stats.on_rtt(20'000);
  EXPECT_DOUBLE_EQ(stats.snapshot(0).jitter_ms, 0.625);
  stats.on_rtt(20'000);
  EXPECT_DOUBLE_EQ(stats.snapshot(0).jitter_ms, 0.5859375);
}

TEST(LinkStats, LossFromSequenceGapsAndLateFill) {
  // Received 1..10 without 4 and 7: 2 missing of 10 = 20 %. 7 then arrives late: 10 %.
  LinkStats stats;
  for (std::uint64_t s = 1; s <= 10; ++s) {
    if (s != 4 && s != 7) stats.on_sequence(s, 0);
  }
  auto snap = stats.snapshot(0);
  EXPECT_EQ(snap.lost, 2U);
  EXPECT_DOUBLE_EQ(snap.loss, 0.2);
  stats.on_sequence(7, 0);
  snap = stats.snapshot(0);
  EXPECT_EQ(snap.reordered, 1U);
  EXPECT_DOUBLE_EQ(snap.loss, 0.1);
  stats.on_sequence(7, 0);
  EXPECT_EQ(stats.snapshot(0).duplicated, 1U);
}

TEST(LinkStats, LossIsMeasuredOverTheSequenceWindow) {
  // Window 10: a gap of 1000 leaves seq 1 far outside; the window ending at 1002 holds only
  // 1001 and 1002 received of 10 slots = 80 % loss. Seq 5 is now older than the window: late.
  LinkStatsConfig config;
  config.sequence_window = 10;
  LinkStats stats(config);
  stats.on_sequence(1, 0);
  stats.on_sequence(1001, 0);
  stats.on_sequence(1002, 0);
  auto snap = stats.snapshot(0);
  EXPECT_DOUBLE_EQ(snap.loss, 0.8);
  stats.on_sequence(5, 0);
  EXPECT_EQ(stats.snapshot(0).late, 1U);
}

TEST(LinkStats, HealthFromSilenceLossAndRtt) {
  LinkStats stats;
  EXPECT_EQ(stats.health(0), LinkHealth::unknown);
  for (std::uint64_t s = 0; s < 100; ++s) stats.on_sequence(s, 1'000'000);
  stats.on_rtt(20'000);
  EXPECT_EQ(stats.health(1'100'000), LinkHealth::good);
  EXPECT_EQ(stats.health(1'300'000), LinkHealth::degraded);  // 300 ms of silence
  EXPECT_EQ(stats.health(2'000'000), LinkHealth::lost);      // 1 s of silence
  stats.on_rtt(400'000);  // p99 of {20, 400} ms = 400 ms > 300 ms
  stats.on_sequence(100, 2'000'000);
  EXPECT_EQ(stats.health(2'000'000), LinkHealth::degraded);
}

TEST(LinkStats, RejectsBadConfig) {
  LinkStatsConfig config;
  config.rtt_window = 0;
  EXPECT_THROW(LinkStats{config}, std::invalid_argument);
  config = LinkStatsConfig{};
  config.sequence_window = 1;
  EXPECT_THROW(LinkStats{config}, std::invalid_argument);
  config = LinkStatsConfig{};
  config.lost_silence_us = config.degraded_silence_us;
  EXPECT_THROW(LinkStats{config}, std::invalid_argument);
  config = LinkStatsConfig{};
  config.degraded_loss = 1.5;
  EXPECT_THROW(LinkStats{config}, std::invalid_argument);
}

TEST(LinkStats, NegativeRttIsIgnored) {
  LinkStats stats;
  stats.on_rtt(-5);
  EXPECT_EQ(stats.snapshot(0).rtt_samples, 0U);
}

}  // namespace
}  // namespace fogbot::console

namespace fogbot::console {
namespace {

TEST(LinkStats, AnyDatagramKeepsTheLinkAliveWithoutTouchingLoss) {
  // Datagrams at 0.9 s, and pong ids 1, 2, 4 (3 lost): loss 1 of 4 = 25 %, health degraded (> 5 %).
  LinkStats stats;
  stats.on_datagram(900'000);
  auto snap = stats.snapshot(1'000'000);
  EXPECT_EQ(snap.health, LinkHealth::good);  // 100 ms of silence, no loss known
  EXPECT_EQ(snap.received, 0U);
  for (std::uint64_t id : {1, 2, 4}) stats.on_sequence(id, 1'000'000);
  snap = stats.snapshot(1'000'000);
  EXPECT_DOUBLE_EQ(snap.loss, 0.25);
  EXPECT_EQ(snap.health, LinkHealth::degraded);
  stats.on_datagram(500'000);  // an older time never moves the last arrival back
  EXPECT_EQ(stats.health(1'900'000), LinkHealth::degraded);  // 900 ms since 1.0 s
  EXPECT_DOUBLE_EQ(stats.snapshot(1'900'000).silence_ms, 900.0);
  EXPECT_EQ(stats.health(2'000'000), LinkHealth::lost);
}

}  // namespace
}  // namespace fogbot::console
