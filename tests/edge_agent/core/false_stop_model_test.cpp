#include "edge_agent/core/false_stop_model.hpp"

#include <gtest/gtest.h>

namespace fogbot::edge {
namespace {

// 50 Hz, no loss, a constant 1 ms delay: the next packet arrives 21 ms after the latest one was sent,
// so a window is silent (expires) exactly when it is shorter than that.
TEST(FalseStopModel, NoLossNoSpreadIsAStep) {
  ArrivalModel model;
  model.period_us = 20000.0;
  model.delay_mean_us = 1000.0;
  EXPECT_DOUBLE_EQ(silence_probability(model, 19999.0), 1.0);  // packet n+1 not even sent
  EXPECT_DOUBLE_EQ(silence_probability(model, 20999.0), 1.0);  // sent, still in flight
  EXPECT_DOUBLE_EQ(silence_probability(model, 21000.0), 0.0);  // arrives exactly at the deadline
}

// No delay: a window in [k T, (k + 1) T) is silent when packets 1..k are all lost, which in the chain
// is p * q^(k - 1) (one burst start, k - 1 continuations).
TEST(FalseStopModel, LossOnlyIsGeometric) {
  ArrivalModel model;
  model.period_us = 20000.0;
  model.burst_start = 0.01;
  model.burst_continue = 0.5;
  EXPECT_DOUBLE_EQ(silence_probability(model, 10000.0), 1.0);
  EXPECT_DOUBLE_EQ(silence_probability(model, 20000.0), 0.01);           // k = 1
  EXPECT_DOUBLE_EQ(silence_probability(model, 50000.0), 0.01 * 0.5);     // k = 2
  EXPECT_DOUBLE_EQ(silence_probability(model, 80000.0), 0.01 * 0.125);   // k = 4
}

// The same window with the continuation known only from 2 bursts' worth of evidence (the uniform
// prior, a = b = 1): after r losses the next continues with r / (r + 1), so 4 losses in a row have
// 0.01 * 1/2 * 2/3 * 3/4 = 0.0025, twice the exact chain's 0.00125: few bursts, heavier tail.
TEST(FalseStopModel, FewBurstsGiveAHeavierTail) {
  ArrivalModel model;
  model.period_us = 20000.0;
  model.burst_start = 0.01;
  model.burst_continue = 0.5;
  model.burst_continue_weight = 2.0;
  EXPECT_DOUBLE_EQ(continuation_probability(model, 1), 0.5);
  EXPECT_DOUBLE_EQ(continuation_probability(model, 3), 0.75);
  EXPECT_NEAR(silence_probability(model, 80000.0), 0.0025, 1e-15);
  model.burst_continue_weight = 1e12;  // a mountain of evidence: the plain chain again
  EXPECT_NEAR(silence_probability(model, 80000.0), 0.00125, 1e-12);
}

// Gaussian arrivals, no loss: with T = 20 ms, mean 0 and sigma 10 ms, a 30 ms window needs packet
// n+1 (10 ms of slack, 1 sigma) to be late: Q(1) = 0.158655. A 50 ms window needs packet n+1 (30 ms,
// 3 sigma) and n+2 (10 ms, 1 sigma) both late: Q(3) Q(1) = 0.0013499 * 0.158655 = 2.1417e-4.
TEST(FalseStopModel, GaussianSpread) {
  ArrivalModel model;
  model.period_us = 20000.0;
  model.spread_us = 10000.0;
  EXPECT_NEAR(silence_probability(model, 30000.0), 0.158655, 1e-6);
  EXPECT_NEAR(silence_probability(model, 50000.0), 0.0013499 * 0.158655, 1e-8);
}

TEST(FalseStopModel, UnknownPeriodIsAlwaysSilent) {
  ArrivalModel model;
  EXPECT_DOUBLE_EQ(silence_probability(model, 1e9), 1.0);
  model.period_us = -5.0;
  EXPECT_DOUBLE_EQ(silence_probability(model, 1e9), 1.0);
}

// Loss only, p = 0.01, q = 0.5, target 1e-4: p q^(k-1) <= 1e-4 needs q^(k-1) <= 0.01, k - 1 >= 6.64,
// so k = 8 packets: the shortest window is 8 T = 160 ms (at 7 T, p q^6 = 1.56e-4 is too much).
TEST(FalseStopModel, ShortestWindowWithinTarget) {
  ArrivalModel model;
  model.period_us = 20000.0;
  model.burst_start = 0.01;
  model.burst_continue = 0.5;
  const double window = shortest_window_us(model, 1e-4, 20000.0, 600000.0, 25.0);
  EXPECT_GE(window, 160000.0);
  EXPECT_LE(window, 160025.0);
  // Bounds: enough at the low end gives the low end; not enough at the high end gives the high end.
  EXPECT_DOUBLE_EQ(shortest_window_us(model, 1e-4, 200000.0, 600000.0, 25.0), 200000.0);
  EXPECT_DOUBLE_EQ(shortest_window_us(model, 1e-4, 20000.0, 100000.0, 25.0), 100000.0);
}

// Silence never grows with the window (the bisection relies on it), here across a lossy, jittery
// 200 Hz link whose window spans many packets.
TEST(FalseStopModel, SilenceFallsWithTheWindow) {
  ArrivalModel model;
  model.period_us = 5000.0;
  model.delay_mean_us = 150000.0;
  model.spread_us = 60000.0;
  model.burst_start = 0.033;
  model.burst_continue = 0.7;
  model.burst_continue_weight = 50.0;
  double previous = 1.0;
  for (double w = 0.0; w <= 600000.0; w += 1000.0) {
    const double p = silence_probability(model, w);
    EXPECT_LE(p, previous + 1e-15) << "at " << w;
    EXPECT_GE(p, 0.0);
    previous = p;
  }
  EXPECT_LT(previous, 1e-6);
}

}  // namespace
}  // namespace fogbot::edge
