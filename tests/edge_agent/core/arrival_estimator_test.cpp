#include "edge_agent/core/arrival_estimator.hpp"

#include <gtest/gtest.h>

#include <random>

namespace fogbot::edge {
namespace {

// Feeds n packets of a source with exact period and constant delay, starting at seq 1.
void feed_regular(ArrivalEstimator& estimator, int n, int64_t period_us, int64_t delay_us) {
  for (int i = 0; i < n; ++i) {
    const int64_t sent = i * period_us;
    estimator.on_packet(sent, sent + delay_us, i == 0 ? 0 : 1);
  }
}

TEST(ArrivalEstimator, InitialWindowUntilWarm) {
  AdaptiveConfig config;
  ArrivalEstimator estimator(config, Source::teleop);
  EXPECT_EQ(estimator.window_us(), 250000);  // teleop initial_us
  feed_regular(estimator, 4, 20000, 1000);   // 4 packets = 3 period samples < warmup 4
  EXPECT_FALSE(estimator.warm());
  EXPECT_EQ(estimator.window_us(), 250000);
  ArrivalEstimator pickup(config, Source::pickup);
  EXPECT_EQ(pickup.window_us(), 1000000);  // pickup initial_us
}

// A configuration that trusts the link from the start (no pessimistic loss prior).
AdaptiveConfig trusting() {
  AdaptiveConfig config;
  config.prior_burst_start = 0.0;
  return config;
}

TEST(ArrivalEstimator, FiftyHertzLosslessGivesTwoAndAHalfPeriods) {
  ArrivalEstimator estimator(trusting(), Source::teleop);
  feed_regular(estimator, 200, 20000, 200);
  ASSERT_TRUE(estimator.warm());
  // Exact period: period -> 20 ms, deviations decay to ~0 (first dev 5 ms, * 0.75^199). No loss:
  // L = min_tolerated_losses 1. window = (1 + 1 + 0.5) * 20 ms + 4 * ~0 = 50 ms,
  // within [2T, 20T] = [40, 400] ms and [20, 250] ms: 5x shorter than the paper's 250 ms.
  EXPECT_NEAR(estimator.period_us(), 20000.0, 1.0);
  EXPECT_DOUBLE_EQ(estimator.tolerated_losses(), 1.0);
  EXPECT_NEAR(static_cast<double>(estimator.window_us()), 50000.0, 10.0);
}

TEST(ArrivalEstimator, FourHertzWindowExceedsPeriod) {
  ArrivalEstimator estimator(trusting(), Source::pickup);
  feed_regular(estimator, 300, 250000, 50000);  // first deviation 62.5 ms * (15/16)^299 ~ 0
  // window = 2.5 * 250 ms = 625 ms: over the period, where a fixed 250 ms window always expires.
  EXPECT_NEAR(static_cast<double>(estimator.window_us()), 625000.0, 100.0);
}

TEST(ArrivalEstimator, PessimisticPriorDecaysOnCleanLink) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  feed_regular(estimator, 400, 20000, 200);  // enough for the first period deviation to decay
  // Prior: 1 % of slots start a burst of mean 2 -> 0.5 bursts/s at 50 Hz; q = 0.5;
  // L = log(1e-3 / 0.5) / log(0.5) = 8.97; window = (1 + 8.97 + 0.5) * 20 ms = 209 ms.
  EXPECT_NEAR(estimator.tolerated_losses(), 8.97, 0.05);
  EXPECT_NEAR(static_cast<double>(estimator.window_us()), 209300.0, 1500.0);
  // Resolved clean slots: after 5000, the fast estimate is 0.01 * exp(-5000/512) = 5.8e-7,
  // 50 * 5.8e-7 = 2.9e-5 bursts/s < budget 1e-3: L = 1, window 50 ms.
  for (int i = 0; i < 50; ++i) estimator.on_resolved(100, 0, 0);
  EXPECT_DOUBLE_EQ(estimator.tolerated_losses(), 1.0);
  EXPECT_NEAR(static_cast<double>(estimator.window_us()), 50000.0, 100.0);
}

TEST(ArrivalEstimator, BurstyLossRaisesToleratedLosses) {
  ArrivalEstimator estimator(trusting(), Source::teleop);
  feed_regular(estimator, 10, 20000, 200);
  // 20000 slots one by one, every 100th starting a burst of 2 losses: burst start -> ~1 % (a
  // saw-tooth between 0.9 % and 1.1 %), mean length 2: q = 0.5;
  // L = log(1e-3 / (0.01 * 50)) / log(0.5) = 8.97 (8.8..9.1 along the saw-tooth).
  for (int i = 0; i < 20000; ++i) estimator.on_resolved(1, i % 100 == 0 ? 1 : 0, i % 100 == 0 ? 2 : 0);
  EXPECT_NEAR(estimator.burst_start_probability(), 0.01, 0.0012);
  EXPECT_NEAR(estimator.mean_burst_length(), 2.0, 1e-6);
  EXPECT_NEAR(estimator.tolerated_losses(), 8.97, 0.2);
  // Longer bursts (mean 4, q = 0.75): L = log(2e-3) / log(0.75) = 21.6 -> clamped to 12;
  // window (1 + 12 + 0.5) * 20 = 270 ms -> source ceiling 250 ms.
  for (int i = 0; i < 20000; ++i) estimator.on_resolved(1, i % 100 == 0 ? 1 : 0, i % 100 == 0 ? 4 : 0);
  EXPECT_DOUBLE_EQ(estimator.tolerated_losses(), 12.0);
  EXPECT_EQ(estimator.window_us(), 250000);
  // Isolated single losses only (mean length 1, q = 0): one tolerated loss is enough.
  ArrivalEstimator single(trusting(), Source::teleop);
  feed_regular(single, 10, 20000, 200);
  for (int i = 0; i < 200; ++i) single.on_resolved(100, 1, 1);
  EXPECT_DOUBLE_EQ(single.tolerated_losses(), 1.0);
}

TEST(ArrivalEstimator, LossBurstDoesNotInflatePeriod) {
  ArrivalEstimator estimator(trusting(), Source::teleop);
  feed_regular(estimator, 100, 20000, 1000);
  const int64_t before = estimator.window_us();
  // A burst of 10 lost packets: next seq gap 11, sent span 220 ms -> period sample 220/11 = 20 ms.
  int64_t sent = 99 * 20000 + 11 * 20000;
  estimator.on_packet(sent, sent + 1000, 11);
  // A burst of 40 lost (gap 41 > max_seq_gap 16): not sampled at all.
  sent += 41 * 20000;
  estimator.on_packet(sent, sent + 1000, 41);
  EXPECT_NEAR(estimator.period_us(), 20000.0, 1.0);
  EXPECT_NEAR(static_cast<double>(estimator.window_us()), static_cast<double>(before), 10.0);
}

TEST(ArrivalEstimator, IdleGapBetweenHoldsIsNotAPeriod) {
  ArrivalEstimator estimator(AdaptiveConfig{}, Source::teleop);
  feed_regular(estimator, 50, 20000, 1000);
  // 2 s idle with consecutive seq (the console stopped sending): span 2 s > ceiling 250 ms, ignored.
  const int64_t sent = 49 * 20000 + 2000000;
  estimator.on_packet(sent, sent + 1000, 1);
  EXPECT_NEAR(estimator.period_us(), 20000.0, 1.0);
}

TEST(ArrivalEstimator, SingleOutlierIgnoredRunReseeds) {
  AdaptiveConfig config;
  ArrivalEstimator estimator(config, Source::pickup);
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

TEST(ArrivalEstimator, JitterWidensWindow) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> jitter(0.0, 20000.0);
  ArrivalEstimator estimator(trusting(), Source::teleop);
  for (int i = 0; i < 500; ++i) {
    const int64_t sent = i * 20000;
    const int64_t delay = 50000 + static_cast<int64_t>(jitter(rng));
    estimator.on_packet(sent, sent + delay, i == 0 ? 0 : 1);
  }
  // The mean deviation of N(0, 20 ms) is 0.8 * 20 = 16 ms: window 50 + 4 * 16 = 114 ms.
  // The EWMA (gain 1/16) fluctuates, so accept [80, 150] ms.
  EXPECT_GE(estimator.window_us(), 80000);
  EXPECT_LE(estimator.window_us(), 150000);
  EXPECT_GT(estimator.delay_dev_us(), 8000.0);
}

TEST(ArrivalEstimator, RejectsBadConfig) {
  AdaptiveConfig config;
  config.min_periods = 0.5;
  EXPECT_THROW(ArrivalEstimator(config, Source::teleop), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::edge
