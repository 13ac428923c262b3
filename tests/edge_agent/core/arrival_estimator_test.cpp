#include "edge_agent/core/arrival_estimator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace fogbot::edge {
namespace {

// Feeds n packets of a source with exact period and constant delay, starting at seq 1. When
// `resolve`, each packet's slot is also reported as resolved (clean) once it has left a 64-slot
// bitmap, as SourceChannel does with the SequenceTracker's counters.
void feed_regular(ArrivalEstimator& estimator, int n, int64_t period_us, int64_t delay_us, bool resolve = false) {
  for (int i = 0; i < n; ++i) {
    const int64_t sent = i * period_us;
    estimator.on_packet(sent, sent + delay_us, i == 0 ? 0 : 1);
    if (resolve && i >= 64) estimator.on_resolved(1, 0, 0);
  }
}

// A configuration that trusts the link from the start (no pessimistic loss prior).
AdaptiveConfig trusting() {
  AdaptiveConfig config;
  config.prior_burst_start = 0.0;
  return config;
}

TEST(ArrivalEstimator, InitialWindowUntilWarm) {
  AdaptiveConfig config;
  ArrivalEstimator estimator(config, Source::teleop);
  EXPECT_EQ(estimator.window_us(), 250000);  // teleop initial_us
  feed_regular(estimator, 4, 20000, 1000);   // 4 packets = 3 period samples < warmup 4
  EXPECT_FALSE(estimator.warm());
  EXPECT_EQ(estimator.window_us(), 250000);
  // Until warm, the deadline is the arrival plus initial_us (the send time does not count).
  EXPECT_EQ(estimator.deadline_us(60000, 61000), 61000 + 250000);
  ArrivalEstimator pickup(config, Source::pickup);
  EXPECT_EQ(pickup.window_us(), 1000000);  // pickup initial_us
}

// A clean 50 Hz link (constant 0.2 ms delay, exact cadence) from a cold start. The pessimistic prior,
// 1 % of packets starting bursts, halves every 40 resolved slots; the budget per packet is
// 1e-3 /s * 0.75 * 20 ms = 1.5e-5.
// * After 250 packets (5 s): 185 slots resolved at the last refresh, prior 0.01 * 2^(-4.6) = 4e-4, far over 1.5e-5,
//   so the window still rides through several lost packets (over 100 ms).
// * After 500 packets (10 s; the send window follows every packet up to the 255th, while the
//   delay's memory fills, then every 16th: the last refresh is at packet 495, 430 slots resolved):
//   prior 0.01 * 2^(-10.75) = 5.8e-6. The cadence spread (a pessimistic T/4 at the start, gain 1/16)
//   has decayed to nothing, the delay is constant: the spread is the 100 us floor. A window between
//   T and 2 T is silent if packet n+1 is lost (5.8e-6) or late: Q(z) <= 1.5e-5 - 5.8e-6 = 9.2e-6
//   gives z = 4.28, send window 20 + 0.2 + 0.428 = 20.63 ms, window after the mean delay 20.43 ms:
//   one period plus half a millisecond, the oracle's window on lan.
TEST(ArrivalEstimator, CleanFiftyHertzSettlesWithinTenSeconds) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  feed_regular(estimator, 250, 20000, 200, true);
  EXPECT_GT(estimator.window_us(), 100000);
  ArrivalEstimator settled(AdaptiveConfig{}, Source::teleop);
  feed_regular(settled, 500, 20000, 200, true);
  EXPECT_NEAR(settled.model().spread_us, 100.0, 1e-6);
  EXPECT_NEAR(static_cast<double>(settled.send_window_us()), 20628.0, 30.0);
  EXPECT_NEAR(static_cast<double>(settled.window_us()), 20428.0, 30.0);
}

// From a cold start the prior (1 % of packets starting bursts of mean 2) wants more than 250 ms at
// 50 Hz (0.01 * P(run >= k) <= 1.5e-5 needs k ~ 14 packets), but without a burst seen the window
// stays at initial_us after the arrival, the paper's 250 ms: a send window of 250 ms plus the mean
// delay (0.2 ms). 300 bursts of mean 12 in 10000 slots then make the model want more than the
// ceiling, which it now gets (at the next refresh, 16 packets on).
TEST(ArrivalEstimator, LongerThanInitialOnlyAfterABurstIsSeen) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  feed_regular(estimator, 10, 20000, 200);
  EXPECT_EQ(estimator.send_window_us(), 250200);
  EXPECT_EQ(estimator.window_us(), 250000);
  EXPECT_EQ(estimator.longest_window_us(), 250000);
  estimator.on_resolved(10000, 300, 3600);
  for (int i = 10; i < 30; ++i) estimator.on_packet(i * 20000, i * 20000 + 200, 1);
  EXPECT_EQ(estimator.send_window_us(), 600000);
  EXPECT_EQ(estimator.longest_window_us(), 600000);
}

// The cap before a burst is seen counts from the arrival, as the paper's window does. On a link of
// constant 150 ms delay the prior wants ~14 lost packets (280 ms) after the 150 ms: more than the cap,
// so the send window is 250 + 150 = 400 ms, and a packet of mean delay (sent at s, arrived at s + 150)
// runs to s + 400 = its arrival + 250 ms, not its arrival + 100 ms (a 250 ms cap from the send time).
// No packet gets more than 250 ms after its own arrival: one that arrived after 10 ms runs to
// s + 260; a late one (300 ms) buys less, s + 400 (its arrival + 100).
TEST(ArrivalEstimator, BeforeABurstTheCapCountsFromTheArrival) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  feed_regular(estimator, 10, 20000, 150000);
  ASSERT_TRUE(estimator.warm());
  EXPECT_EQ(estimator.send_window_us(), 400000);
  EXPECT_EQ(estimator.window_us(), 250000);
  const int64_t s = 1000000;
  EXPECT_EQ(estimator.deadline_us(s, s + 150000), s + 400000);
  EXPECT_EQ(estimator.deadline_us(s, s + 10000), s + 10000 + 250000);
  EXPECT_EQ(estimator.deadline_us(s, s + 300000), s + 400000);
  // Without losses the deadline never passes the arrival + 250 ms, whatever the send time says.
  for (int64_t delay = 0; delay <= 500000; delay += 25000) {
    EXPECT_LE(estimator.deadline_us(s, s + delay), s + delay + 250000) << delay;
  }
}

// While the delay's memory (1 / delay_gain = 256 samples) fills, the send window is recomputed at
// every packet: a late packet after 10 clean ones (delay 1 ms, then 60 ms) moves the sample spread
// at once (upper semi-variance ~ 2 * 59^2 / 11 ms^2: ~25 ms), and the window with it. Once the memory
// is full (256 packets), the window waits for the next refresh, refresh_packets (16) packets on.
TEST(ArrivalEstimator, SendWindowFollowsEveryPacketWhileTheDelayMemoryFills) {
  ArrivalEstimator filling(trusting(), Source::teleop);
  feed_regular(filling, 10, 20000, 1000);
  const int64_t before = filling.send_window_us();
  filling.on_packet(10 * 20000, 10 * 20000 + 60000, 1);
  EXPECT_GT(filling.send_window_us(), before + 10000);
  ArrivalEstimator full(trusting(), Source::teleop);
  feed_regular(full, 256, 20000, 1000);
  const int64_t settled = full.send_window_us();
  full.on_packet(256 * 20000, 256 * 20000 + 60000, 1);
  EXPECT_EQ(full.send_window_us(), settled);
  for (int i = 257; i < 272; ++i) full.on_packet(i * 20000, i * 20000 + 1000, 1);
  EXPECT_GT(full.send_window_us(), settled);  // the 16th packet after the memory filled
}

// The loss counts' long memory is a time (loss_memory_us, 1310.72 s) as well as a count (1 /
// loss_gain = 65536 slots): 1310.72 s / 20 ms = 65536 slots at 50 Hz (the count alone), / 5 ms =
// 262144 at 200 Hz, / 250 ms = 5243 at 4 Hz (the count's 65536 holds); capped at 2^20 slots. Until
// warm the period is unknown: the count.
TEST(ArrivalEstimator, LossMemoryLastsTheSameTimeAtEverySendRate) {
  auto gain_at = [](int64_t period_us, int packets, double memory_us = 1.31072e9) {
    AdaptiveConfig config = trusting();
    config.loss_memory_us = memory_us;
    ArrivalEstimator estimator(config, period_us > 100000 ? Source::pickup : Source::teleop);
    feed_regular(estimator, packets, period_us, 1000);
    return estimator.loss_gain();
  };
  EXPECT_DOUBLE_EQ(gain_at(5000, 3), 1.0 / 65536.0);  // 2 period samples: not warm
  EXPECT_DOUBLE_EQ(gain_at(20000, 20), 1.0 / 65536.0);
  EXPECT_DOUBLE_EQ(gain_at(10000, 20), 1.0 / 131072.0);
  EXPECT_DOUBLE_EQ(gain_at(5000, 20), 1.0 / 262144.0);
  EXPECT_DOUBLE_EQ(gain_at(250000, 20), 1.0 / 65536.0);
  EXPECT_DOUBLE_EQ(gain_at(100, 20), 1.0 / 1048576.0);
  EXPECT_DOUBLE_EQ(gain_at(5000, 20, 0.0), 1.0 / 65536.0);  // 0: the count alone
}

// The same bursts fed at 200 Hz are remembered longer than with the count alone: 20 bursts of 2, one
// per 1000 slots, then 300000 clean slots (1500 s at 200 Hz). The burst start estimate is bursts over
// slots, both decayed. The bursts, on average 309500 slots old: exp(-309500 / 65536) with the count
// (1/65536 per slot), exp(-309500 / 262144) with the time (1/262144): 34.5 times more kept. The
// slots, 320000 in all: 65536 (1 - exp(-320000 / 65536)) = 65037 against 262144 (1 - exp(-320000 /
// 262144)) = 184810. So the estimate is 34.5 * 65037 / 184810 = 12.1 times the count's (12.2 with
// the batches' decay weights). At 50 Hz the memory is the count's and the estimates are equal to the
// bit.
TEST(ArrivalEstimator, AFasterSendersBurstsAreCountedOverTheSameTime) {
  auto fed = [](int64_t period_us, double memory_us) {
    AdaptiveConfig config = trusting();
    config.loss_memory_us = memory_us;
    ArrivalEstimator estimator(config, Source::teleop);
    feed_regular(estimator, 10, period_us, 1000);  // warm: the period is known
    for (int i = 0; i < 20; ++i) estimator.on_resolved(1000, 1, 2);
    estimator.on_resolved(300000, 0, 0);
    return estimator;
  };
  const double by_time = fed(5000, 1.31072e9).burst_start_probability();
  const double by_count = fed(5000, 0.0).burst_start_probability();
  EXPECT_NEAR(by_time / by_count, 12.2, 0.3);
  EXPECT_EQ(fed(20000, 1.31072e9).burst_start_probability(), fed(20000, 0.0).burst_start_probability());
  EXPECT_EQ(fed(20000, 1.31072e9).model().burst_continue, fed(20000, 0.0).model().burst_continue);
}

TEST(ArrivalEstimator, PriorHalvesEveryHalfLife) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  EXPECT_DOUBLE_EQ(estimator.burst_start_probability(), 0.01);
  estimator.on_resolved(40, 0, 0);
  EXPECT_DOUBLE_EQ(estimator.burst_start_probability(), 0.005);
  estimator.on_resolved(40, 0, 0);
  EXPECT_DOUBLE_EQ(estimator.burst_start_probability(), 0.0025);
}

// 10000 resolved slots holding 100 bursts of 150 lost slots in all, in one batch on a new estimator.
// Burst start per slot after an arrival = 100 / (10000 - 150) = 0.010152 (the batch's decay weight
// cancels in the ratio; the prior is 0.01 * 2^-250 by now). The batch's slots count with their mean
// decay (1 - (1 - 1/65536)^10000) / (10000 / 65536) = 0.92745. Continuation posterior: the prior
// counts as 8 bursts of 2 (8 continuations, 8 ends); the data add (150 - 100) * 0.92738 = 46.37
// continuations and 92.74 ends: mean 54.37 / 155.12 = 0.35052, weight 155.12.
TEST(ArrivalEstimator, LossCountsGiveTheChain) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  feed_regular(estimator, 10, 20000, 200);
  estimator.on_resolved(10000, 100, 150);
  const ArrivalModel model = estimator.model();
  const double w = -std::expm1(10000.0 * std::log1p(-1.0 / 65536.0)) / (10000.0 / 65536.0);
  EXPECT_NEAR(w, 0.92745, 1e-5);
  EXPECT_NEAR(model.burst_start, 100.0 / 9850.0, 1e-9);
  EXPECT_NEAR(model.burst_continue, (50.0 * w + 8.0) / (150.0 * w + 16.0), 1e-9);
  EXPECT_NEAR(model.burst_continue, 0.35052, 1e-4);
  EXPECT_NEAR(model.burst_continue_weight, 150.0 * w + 16.0, 1e-9);
  EXPECT_NEAR(estimator.mean_burst_length(), (150.0 * w + 16.0) / (100.0 * w + 8.0), 1e-9);
}

// A link that was clean for 60000 slots and turns bad: one burst every 20 slots for 512 slots. The
// long memory (1/65536 per slot) sees 25.6 bursts in ~57000 slots, 4.5e-4; the fast one (1/512) holds
// 25.6 * (1 - e^-1) = 16.2 of them within its ~512 slots, and counts 16.2 - 2 sqrt(16.2) = 8.1 beyond
// its noise: 8.1 / (512 - 16) = 0.016 per slot, which the model takes at once.
TEST(ArrivalEstimator, FastCountsCatchALinkTurningWorse) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  estimator.on_resolved(60000, 0, 0);
  for (int i = 0; i < 512; ++i) estimator.on_resolved(1, i % 20 == 0 ? 1 : 0, i % 20 == 0 ? 1 : 0);
  EXPECT_NEAR(estimator.burst_start_probability(), 0.016, 0.003);
}

TEST(ArrivalEstimator, LossBurstDoesNotInflatePeriod) {
  ArrivalEstimator estimator(trusting(), Source::teleop);
  feed_regular(estimator, 100, 20000, 1000);
  // A burst of 10 lost packets: next seq gap 11, sent span 220 ms -> period sample 220/11 = 20 ms.
  int64_t sent = 99 * 20000 + 11 * 20000;
  estimator.on_packet(sent, sent + 1000, 11);
  // A burst of 40 lost (gap 41 > max_seq_gap 16): not sampled at all.
  sent += 41 * 20000;
  estimator.on_packet(sent, sent + 1000, 41);
  EXPECT_NEAR(estimator.period_us(), 20000.0, 1.0);
}

TEST(ArrivalEstimator, IdleGapBetweenHoldsIsNotAPeriod) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  feed_regular(estimator, 50, 20000, 1000);
  // 2 s idle with consecutive seq (the console stopped sending): span 2 s > ceiling 600 ms, ignored.
  const int64_t sent = 49 * 20000 + 2000000;
  estimator.on_packet(sent, sent + 1000, 1);
  EXPECT_NEAR(estimator.period_us(), 20000.0, 1.0);
}

TEST(ArrivalEstimator, SingleOutlierIgnoredRunReseeds) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::pickup);
  feed_regular(estimator, 50, 50000, 1000);  // 20 Hz
  int64_t sent = 49 * 50000;
  // One 250 ms gap (> 4 * 50 ms): ignored.
  sent += 250000;
  estimator.on_packet(sent, sent + 1000, 1);
  EXPECT_NEAR(estimator.period_us(), 50000.0, 1.0);
  // Then the source really runs at 4 Hz: the 3rd outlier in a row re-seeds the period at 250 ms.
  for (int i = 0; i < 3; ++i) {
    sent += 250000;
    estimator.on_packet(sent, sent + 1000, 1);
  }
  EXPECT_NEAR(estimator.period_us(), 250000.0, 1.0);
}

// Delays N(50 ms, 20 ms), 2000 packets: the mean and the upper spread are learnt (gain 1/256, so
// about 256 samples in memory: a few per cent of noise), and the model widens the spread by
// 1 + 1 / sqrt(256) = 1.0625 for that noise: ~21.3 ms.
TEST(ArrivalEstimator, LearnsDelayMeanAndUpperSpread) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> delay(50000.0, 20000.0);
  ArrivalEstimator estimator(trusting(), Source::teleop);
  for (int i = 0; i < 2000; ++i) {
    const int64_t sent = i * 20000;
    estimator.on_packet(sent, sent + static_cast<int64_t>(delay(rng)), i == 0 ? 0 : 1);
  }
  EXPECT_NEAR(estimator.delay_mean_us(), 50000.0, 3000.0);
  EXPECT_NEAR(estimator.model().spread_us, 21250.0, 3000.0);
}

// Early packets (a reordered packet that skipped the queue arrives at once) do not widen the spread:
// only the upper side of the delay can make a window expire.
TEST(ArrivalEstimator, EarlyPacketsDoNotWidenTheSpread) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> delay(50000.0, 5000.0);
  ArrivalEstimator estimator(trusting(), Source::teleop);
  for (int i = 0; i < 600; ++i) {
    const int64_t sent = i * 20000;
    estimator.on_packet(sent, sent + static_cast<int64_t>(delay(rng)), i == 0 ? 0 : 1);
  }
  const double before = estimator.model().spread_us;
  ASSERT_GT(before, 4000.0);
  for (int i = 0; i < 20; ++i) estimator.on_delay_only(0, 0);  // delay 0: 50 ms early
  EXPECT_LE(estimator.model().spread_us, before);
}

// The deadline counts from the send time: after a clean 50 Hz run (send window W, delay 1 ms), a
// packet sent at s gets s + W whether it arrived after 1 ms or after 15 ms; one that arrives later
// than W - floor still gets the floor (6 ms) after its arrival; one stamped in the future (a clock
// mapping error, tolerated up to 50 ms) gets no more than the ceiling (600 ms) after its arrival.
TEST(ArrivalEstimator, DeadlineFromSendTimeWithinFloorAndCeiling) {
  ArrivalEstimator estimator(trusting(), Source::teleop);
  feed_regular(estimator, 600, 20000, 1000);
  const int64_t w = estimator.send_window_us();
  ASSERT_GT(w, 20000);
  ASSERT_LT(w, 23000);
  const int64_t s = 20000000;
  EXPECT_EQ(estimator.deadline_us(s, s + 1000), s + w);
  EXPECT_EQ(estimator.deadline_us(s, s + 15000), s + w);
  EXPECT_EQ(estimator.deadline_us(s, s + w), s + w + 6000);
  ArrivalEstimator slow(trusting(), Source::teleop);
  // 300 bursts of mean length 12 in 10000 slots: q ~ 0.92, so p q^(k-1) <= 1.5e-5 needs k ~ 100: the
  // model wants more than the ceiling.
  slow.on_resolved(10000, 300, 3600);
  feed_regular(slow, 600, 20000, 1000);
  ASSERT_EQ(slow.send_window_us(), 600000);  // the ceiling
  EXPECT_EQ(slow.deadline_us(s + 40000, s), s + 600000);
}

// With min_tolerated_losses 1 the send window covers at least one lost packet: >= 2 periods.
TEST(ArrivalEstimator, MinimumToleratedLosses) {
  AdaptiveConfig config = trusting();
  config.min_tolerated_losses = 1.0;
  ArrivalEstimator estimator(config, Source::teleop);
  feed_regular(estimator, 600, 20000, 200);
  EXPECT_GE(estimator.send_window_us(), 40000);
  EXPECT_LE(estimator.send_window_us(), 40100);
}

// Runs longer than max(16 packets, 250 ms) are outages: 16 packets at 50 Hz (12.5 would be 250 ms),
// 50 packets at 200 Hz (a 17-packet burst, 85 ms, is ordinary bursty loss there).
TEST(ArrivalEstimator, OutagesAreLongerThanSixteenPacketsAndAQuarterSecond) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  EXPECT_EQ(estimator.longest_burst_slots(), 16U);  // not warm yet
  feed_regular(estimator, 10, 20000, 200);
  EXPECT_EQ(estimator.longest_burst_slots(), 16U);
  ArrivalEstimator fast(AdaptiveConfig{}, Source::teleop);
  feed_regular(fast, 10, 5000, 200);
  EXPECT_EQ(fast.longest_burst_slots(), 50U);
}

TEST(ArrivalEstimator, RejectsBadConfig) {
  AdaptiveConfig config;
  config.model_budget_fraction = 0.0;
  EXPECT_THROW(ArrivalEstimator(config, Source::teleop), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::edge
