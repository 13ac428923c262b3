#include "server/ibvs/gain_schedule.hpp"

#include <cmath>

#include <gtest/gtest.h>

namespace fogbot::server::ibvs {
namespace {

TEST(GainSchedule, StabilityLimitsMatchTheAnchors) {
  // 2 sin(pi / (2 (2d+1))): d=0 -> 2, d=1 -> 2 sin(pi/6) = 1, d=2 -> 2 sin(pi/10) = 0.618,
  // d=3 -> 2 sin(pi/14) = 0.445 (the bound: 1, 0.618, 0.445 for d = 1, 2, 3).
  EXPECT_NEAR(stability_limit_gain(0), 2.0, 1e-12);
  EXPECT_NEAR(stability_limit_gain(1), 1.0, 1e-12);
  EXPECT_NEAR(stability_limit_gain(2), 0.618, 1e-3);
  EXPECT_NEAR(stability_limit_gain(3), 0.445, 1e-3);
}

TEST(GainSchedule, StabilityLimitIsTheEdgeOfTheDelayedLoop) {
  // Simulate e[k+1] = e[k] - K e[k-d] for d = 2: at 0.95 of the limit the error decays, at 1.05 it
  // grows (after 400 steps).
  auto run = [](double K, int d) {
    std::vector<double> e(static_cast<size_t>(d) + 1, 1.0);
    for (int k = 0; k < 400; ++k) e.push_back(e.back() - K * e[e.size() - 1 - static_cast<size_t>(d)]);
    return std::abs(e.back());
  };
  EXPECT_LT(run(0.95 * stability_limit_gain(2), 2), 1e-2);
  EXPECT_GT(run(1.05 * stability_limit_gain(2), 2), 1.0);
}

TEST(GainSchedule, CriticalDampingGainDoesNotOvershoot) {
  // d^d/(d+1)^(d+1): d=1 -> 1/4, d=2 -> 4/27, d=3 -> 27/256. A step response at that gain stays
  // positive (no sign change); at twice it, it overshoots below zero.
  EXPECT_NEAR(critical_damping_gain(0), 1.0, 1e-12);
  EXPECT_NEAR(critical_damping_gain(1), 0.25, 1e-12);
  EXPECT_NEAR(critical_damping_gain(2), 4.0 / 27.0, 1e-12);
  EXPECT_NEAR(critical_damping_gain(3), 27.0 / 256.0, 1e-12);
  auto min_error = [](double K, int d) {
    std::vector<double> e(static_cast<size_t>(d) + 1, 1.0);
    double lowest = 1.0;
    for (int k = 0; k < 200; ++k) {
      e.push_back(e.back() - K * e[e.size() - 1 - static_cast<size_t>(d)]);
      lowest = std::min(lowest, e.back());
    }
    return lowest;
  };
  EXPECT_GE(min_error(critical_damping_gain(3), 3), -1e-9);
  EXPECT_LT(min_error(2.0 * critical_damping_gain(3), 3), -0.01);
}

TEST(GainSchedule, AnchorFourHertzQuarterSecond) {
  // T = 0.25 s, delay 0.25 s -> d = 1 -> K = 0.25 -> lambda = 0.25 / 0.25 = 1 per second.
  EXPECT_NEAR(scheduled_lambda(5.0, 0.25, 0.25), 1.0, 1e-12);
}

TEST(GainSchedule, FallsWithRoundTripAndIsCappedByTheNominal) {
  // At 5 Hz (T = 0.2): delay 0.2 -> d=1 -> 0.25/0.2 = 1.25; 0.4 -> d=2 -> (4/27)/0.2 = 0.741;
  // 0.6 -> d=3 -> (27/256)/0.2 = 0.527. Nominal 1.0 caps the first. Delay 0 -> 1/0.2 = 5 -> capped.
  EXPECT_NEAR(scheduled_lambda(1.0, 0.2, 0.2), 1.0, 1e-12);
  EXPECT_NEAR(scheduled_lambda(2.0, 0.2, 0.2), 1.25, 1e-12);
  EXPECT_NEAR(scheduled_lambda(2.0, 0.2, 0.4), 0.7407, 1e-4);
  EXPECT_NEAR(scheduled_lambda(2.0, 0.2, 0.6), 0.5273, 1e-4);
  EXPECT_NEAR(scheduled_lambda(2.0, 0.2, 0.0), 2.0, 1e-12);
  EXPECT_NEAR(scheduled_lambda(2.0, 0.2, -1.0), 2.0, 1e-12);
  // Monotonic in the delay.
  double previous = scheduled_lambda(10.0, 0.2, 0.0);
  for (double delay = 0.05; delay < 2.0; delay += 0.05) {
    const double now = scheduled_lambda(10.0, 0.2, delay);
    EXPECT_LE(now, previous + 1e-12);
    previous = now;
  }
}

}  // namespace
}  // namespace fogbot::server::ibvs
