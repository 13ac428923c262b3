// Randomised network scenarios (seeded, virtual time): jitter, loss, bursts, reordering and
// duplication against the whole CommandUnit. The network here is a small local model, so these tests
// depend only on the command core.

#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "edge_agent/core/command_unit.hpp"
#include "tests/edge_agent/core/harness.hpp"

namespace fogbot::edge {
namespace {

using test::Delivery;
using test::drive;
using test::replay;
using test::Trace;

struct Network {
  double delay_ms = 0;
  double jitter_ms = 0;  // standard deviation, normal, truncated at 0
  double loss = 0;       // independent loss probability
  double duplicate = 0;  // probability of a second copy, delayed independently
};

// A source sending `linear` every period_us from start_us to end_us (exclusive), through `net`.
std::vector<Delivery> stream(Source source, int64_t start_us, int64_t end_us, int64_t period_us,
                             const Network& net, uint64_t seed, float linear = 0.4F,
                             uint64_t first_seq = 1, uint16_t ttl_ms = 1000) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> jitter(0.0, net.jitter_ms * 1000.0);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<Delivery> out;
  uint64_t seq = first_seq;
  auto delay = [&] {
    return static_cast<int64_t>(std::max(0.0, net.delay_ms * 1000.0 + jitter(rng)));
  };
  for (int64_t sent = start_us; sent < end_us; sent += period_us, ++seq) {
    const DriveCommand command = drive(source, seq, sent, linear, true, ttl_ms);
    const bool lost = unit(rng) < net.loss;
    if (!lost) out.push_back(Delivery{sent + delay(), false, command});
    if (unit(rng) < net.duplicate) out.push_back(Delivery{sent + delay(), false, command});
  }
  return out;
}

TEST(Scenario, FiftyHertzWifiNoFalseStops) {
  CommandUnit unit{EdgeConfig{}};
  // wifi-like: 20 ms +- 10 ms, 0.5 % loss, 1 % duplicates, 60 s held.
  const Network wifi{20.0, 10.0, 0.005, 0.01};
  const std::vector<Delivery> deliveries = stream(Source::teleop, 0, 60000000, 20000, wifi, 11);
  const Trace trace = replay(unit, deliveries, 0, 60000000);
  // 0.5 % independent loss: bursts start in ~0.5 % of slots (0.25/s), mostly single losses; the
  // burst length's prior (8 bursts of 2) still weighs against the ~15 bursts seen. The send window
  // has to ride through a few losses plus the 10 ms jitter's tail: ~100 to 150 ms after the mean
  // delay. Expect no false stop, and a window under 200 ms.
  EXPECT_EQ(trace.count(EdgeEvent::window_expired), 0);
  const SourceStatus status = unit.source_status(Source::teleop);
  EXPECT_LT(status.window_us, 200000);
  EXPECT_GT(status.reordered, 0U);      // 10 ms jitter on 20 ms spacing reorders some
  EXPECT_GT(status.duplicated, 0U);
  // Every copy that arrived within the 60 s replay is counted once.
  const auto arrived = std::count_if(deliveries.begin(), deliveries.end(),
                                     [](const Delivery& d) { return d.arrival_us <= 60000000; });
  EXPECT_EQ(status.received, static_cast<uint64_t>(arrived));
}

TEST(Scenario, FiftyHertzLteWithinCeilingNoFalseStops) {
  CommandUnit unit{EdgeConfig{}};
  // lte-like: 50 ms +- 20 ms, 2 % loss, 30 s held.
  const Network lte{50.0, 20.0, 0.02, 0.0};
  const Trace trace = replay(unit, stream(Source::teleop, 0, 30000000, 20000, lte, 12), 0, 30000000);
  // 2 % independent loss at 50 Hz: 1 burst/s of mean length ~1.02 (the prior of 8 bursts of 2 still
  // counts against ~30 seen). The send window rides through a lost packet and the 20 ms jitter's
  // tail: 2 T + 4.3 sigma ~ 40 + 90 = 130 ms after the mean delay. Expect no false stop, a window
  // over 114 ms (one lost packet and 3.5 sigma), within the 600 ms ceiling.
  EXPECT_EQ(trace.count(EdgeEvent::window_expired), 0);
  EXPECT_GT(unit.source_status(Source::teleop).window_us, 114000);
  EXPECT_LE(unit.source_status(Source::teleop).window_us, 600000);
  EXPECT_GT(unit.source_status(Source::teleop).lost, 0U);
}

TEST(Scenario, FourHertzIbvsNoFalseStopsAdaptiveButFixedFails) {
  const Network lte{50.0, 20.0, 0.02, 0.0};
  // The cloud controller at 4 Hz, 60 s.
  const std::vector<Delivery> deliveries = stream(Source::pickup, 0, 60000000, 250000, lte, 13, 0.2F);
  CommandUnit adaptive{EdgeConfig{}};
  const Trace good = replay(adaptive, deliveries, 0, 60000000);
  // The send window covers at least one lost packet at 4 Hz (500 ms) plus the jitter's tail, within
  // the 1.5 s ceiling: in 60 s at 4 Hz (240 packets) little loss has been seen and the prior's
  // burst length still counts. No expiry.
  EXPECT_EQ(good.count(EdgeEvent::window_expired), 0);
  const int64_t window = adaptive.source_status(Source::pickup).window_us;
  EXPECT_GT(window, 500000);
  EXPECT_LE(window, 1500000);
  EdgeConfig fixed_config;
  fixed_config.mode = LivenessMode::fixed;
  CommandUnit fixed{fixed_config};
  const Trace bad = replay(fixed, deliveries, 0, 60000000);
  // Fixed 250 ms on a 250 ms period + jitter: the window expires about every other packet.
  EXPECT_GT(bad.count(EdgeEvent::window_expired), 100);
}

TEST(Scenario, LossBurstStopsThenResumesWithoutInflatedWindow) {
  EdgeConfig config;
  config.adaptive.prior_burst_start = 0.0;  // a clean link, trusted from the start
  CommandUnit unit{config};
  const Network lan{0.2, 0.1, 0.0, 0.0};
  std::vector<Delivery> deliveries = stream(Source::teleop, 0, 10000000, 20000, lan, 14);
  int64_t window_before = 0;
  // Drop every packet sent in [5.0, 5.4) s: a 400 ms burst (20 packets, seq gap 21 > 16).
  std::erase_if(deliveries, [](const Delivery& d) {
    return d.command.sent_us >= 5000000 && d.command.sent_us < 5400000;
  });
  const Trace trace = replay(unit, deliveries, 0, 10000000, [&](int64_t now) {
    if (now == 4995000) window_before = unit.source_status(Source::teleop).window_us;
  });
  // The burst is longer than the ~21 ms window: exactly one (true) expiry, then motion resumes. A
  // 20-slot run (400 ms) is over max(16 packets, 250 ms): an outage, kept out of both the period and
  // the loss model, so the window after it is the one before.
  EXPECT_EQ(trace.count(EdgeEvent::window_expired), 1);
  EXPECT_EQ(trace.count(EdgeEvent::source_on), 2);
  EXPECT_EQ(unit.source_status(Source::teleop).lost, 20U);
  EXPECT_NEAR(static_cast<double>(unit.source_status(Source::teleop).window_us),
              static_cast<double>(window_before), 2000.0);
  EXPECT_LT(window_before, 70000);
}

TEST(Scenario, DuplicatesAndReorderedCopiesNeverProlongMotion) {
  EdgeConfig config;
  config.mode = LivenessMode::fixed;
  CommandUnit unit{config};
  const Network lan{0.2, 0.05, 0.0, 0.0};
  std::vector<Delivery> deliveries = stream(Source::teleop, 0, 2000000, 20000, lan, 15);
  const int64_t last_arrival =
      std::max_element(deliveries.begin(), deliveries.end(), [](const Delivery& a, const Delivery& b) {
        return a.arrival_us < b.arrival_us;
      })->arrival_us;
  // Late copies of every old packet (a looping network) trickle in for 1 s after the release.
  std::mt19937_64 rng(16);
  std::uniform_int_distribution<int64_t> later(1000, 1000000);
  const std::size_t originals = deliveries.size();
  for (std::size_t i = 0; i < originals; ++i) {
    Delivery copy = deliveries[i];
    copy.arrival_us = last_arrival + later(rng);
    deliveries.push_back(copy);
  }
  const Trace trace = replay(unit, deliveries, 0, 3500000);
  // Fixed window: off at the first tick at or after last_arrival + 250 ms; never on again.
  for (std::size_t i = 0; i < trace.outputs.size(); ++i) {
    if (trace.tick_us[i] >= last_arrival + 250000 + 5000) {
      EXPECT_FALSE(trace.outputs[i].active_source.has_value()) << "at " << trace.tick_us[i];
    }
  }
  EXPECT_EQ(trace.count(EdgeEvent::source_on), 1);
  EXPECT_EQ(unit.source_status(Source::teleop).duplicated + unit.source_status(Source::teleop).reordered,
            originals);
  EXPECT_FLOAT_EQ(trace.outputs.back().setpoint.linear_mps, 0.0F);
}

TEST(Scenario, LostStopCopiesLastCopyStillStopsOnNextTick) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> unit01(0.0, 1.0);
  int runs = 0;
  for (int trial = 0; trial < 50; ++trial) {
    CommandUnit unit{EdgeConfig{}};
    const Network wifi{20.0, 5.0, 0.0, 0.0};
    std::vector<Delivery> deliveries = stream(Source::teleop, 0, 1000000, 20000, wifi, 100 + static_cast<uint64_t>(trial));
    // Release at 1 s: three stop copies (seq 51) 1 ms apart; copy k survives with probability 0.5,
    // at least one is forced to survive (the all-lost case is the window's job).
    const int survivor = static_cast<int>(unit01(rng) * 3.0);
    int64_t first_arrival = INT64_MAX;
    for (int copy = 0; copy < 3; ++copy) {
      if (copy != survivor && unit01(rng) < 0.5) continue;
      Delivery stop;
      stop.is_stop = true;
      stop.command = drive(Source::teleop, 51, 1000000 + copy * 1000, 0.0F);
      stop.arrival_us = stop.command.sent_us + 20000 + static_cast<int64_t>(unit01(rng) * 5000.0);
      first_arrival = std::min(first_arrival, stop.arrival_us);
      deliveries.push_back(stop);
    }
    const Trace trace = replay(unit, deliveries, 0, 1600000);
    // Ramp start = first tick whose set-point is below the previous one: the first tick at or after
    // the first surviving copy, i.e. within one 5 ms tick of its arrival.
    int64_t ramp_start = -1;
    for (std::size_t i = 1; i < trace.outputs.size(); ++i) {
      if (trace.tick_us[i] >= 1000000 &&
          trace.outputs[i].setpoint.linear_mps < trace.outputs[i - 1].setpoint.linear_mps) {
        ramp_start = trace.tick_us[i];
        break;
      }
    }
    ASSERT_GE(ramp_start, first_arrival);
    EXPECT_LT(ramp_start - first_arrival, 5000);
    ++runs;
  }
  EXPECT_EQ(runs, 50);
}

}  // namespace
}  // namespace fogbot::edge
