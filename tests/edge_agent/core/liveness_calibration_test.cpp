// The adaptive window's loss model against seeded burst processes: does a source false-stop as often
// as its model says it will? A SourceChannel drives without a pause; every packet is lost by a
// Gilbert chain (a burst starts after a delivered packet with probability p, continues with c) or
// delivered after a Gaussian delay. At every accepted packet the model's own probability that no
// later packet arrives by the deadline it set is summed ("aimed", each accepted packet standing for
// the periods since the previous one), beside the false stops that happened (the next accepted
// packet came after that deadline). Only the packets after the link's 10th burst count: before the
// first bursts no model can know the link (docs/edge_core.md, "Cold start"). The budget is 1e-2 per
// held second instead of 1e-3, so that a few thousand seconds give enough false stops to judge
// (~0.75 % of driven seconds). Deterministic: seeded generators, no clock.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "edge_agent/core/false_stop_model.hpp"
#include "edge_agent/core/source_channel.hpp"

namespace fogbot::edge {
namespace {

struct Link {
  double burst_start;     // P(lost | the packet before arrived)
  double burst_continue;  // P(lost | the packet before was lost)
  double delay_mean_us;
  double delay_sd_us;     // Gaussian, cut at 0 (as netsim's normal jitter)
};

struct Outcome {
  double aimed = 0.0;
  uint64_t measured = 0;
  uint64_t bursts = 0;
};

Outcome drive(const Link& link, int64_t period_us, double drive_s, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  auto normal = [&] {
    // Box-Muller: the same numbers on every standard library.
    const double u1 = 1.0 - uniform(rng);
    const double u2 = uniform(rng);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  };
  struct Copy {
    int64_t arrival_us;
    uint64_t seq;
    int64_t sent_us;
    uint64_t bursts_before;
  };
  std::vector<Copy> copies;
  bool lost_before = false;
  uint64_t bursts = 0;
  const auto packets = static_cast<uint64_t>(drive_s * 1e6 / static_cast<double>(period_us));
  for (uint64_t seq = 1; seq <= packets; ++seq) {
    const int64_t sent = static_cast<int64_t>(seq) * period_us;
    const bool lost = uniform(rng) < (lost_before ? link.burst_continue : link.burst_start);
    if (!lost) {
      const double delay = std::max(0.0, link.delay_mean_us + link.delay_sd_us * normal());
      copies.push_back(Copy{sent + static_cast<int64_t>(std::llround(delay)), seq, sent, bursts});
    } else if (!lost_before) {
      ++bursts;
    }
    lost_before = lost;
  }
  std::stable_sort(copies.begin(), copies.end(),
                   [](const Copy& a, const Copy& b) { return a.arrival_us < b.arrival_us; });

  EdgeConfig config;
  config.adaptive.false_stop_budget_per_s = 1e-2;
  SourceChannel channel(Source::teleop, config);
  Outcome out;
  out.bursts = bursts;
  bool counted_deadline = false;
  int64_t deadline_us = 0;
  int64_t previous_sent_us = 0;
  for (const Copy& c : copies) {
    DriveCommand command;
    command.source = Source::teleop;
    command.seq = c.seq;
    command.sent_us = c.sent_us;
    command.linear_mps = 0.4F;
    command.deadman = true;
    command.ttl_ms = 500;
    if (channel.on_drive(command, c.arrival_us, false).verdict != DriveVerdict::accepted) continue;
    if (counted_deadline && c.arrival_us >= deadline_us) ++out.measured;
    const double periods = static_cast<double>(c.sent_us - previous_sent_us) / static_cast<double>(period_us);
    previous_sent_us = c.sent_us;
    deadline_us = channel.deadline_us();
    counted_deadline = c.bursts_before >= 10 && channel.estimator().warm();
    if (counted_deadline) {
      const double window_us = static_cast<double>(deadline_us - c.sent_us);
      out.aimed += periods * silence_probability(channel.estimator().model(), window_us);
    }
  }
  return out;
}

// wifi's statistics (docs/netsim.md): bursts start after 0.1 % of the packets, mean length 2, delay
// 20 +- 10 ms; the window is set by its few long bursts. 3 x 4000 s at 50 Hz: 3 bursts a minute, ~600
// in all, ~86 false stops aimed (measured 97 when written; a model that halves the burst start
// probability measures 170, and fails).
TEST(LivenessCalibration, WifiLikeBurstsFalseStopAsOftenAsTheModelAims) {
  const Link wifi{0.001, 0.5, 20000.0, 10000.0};
  Outcome total;
  for (uint64_t seed = 1; seed <= 3; ++seed) {
    const Outcome o = drive(wifi, 20000, 4000.0, seed);
    total.aimed += o.aimed;
    total.measured += o.measured;
    total.bursts += o.bursts;
  }
  EXPECT_GT(total.bursts, 400U);
  ASSERT_GT(total.aimed, 40.0);
  const double ratio = static_cast<double>(total.measured) / total.aimed;
  EXPECT_GT(ratio, 0.6) << total.measured << " false stops, aimed " << total.aimed;
  EXPECT_LT(ratio, 1.4) << total.measured << " false stops, aimed " << total.aimed;
}

// lte's: losses 1.5 % with 25 % correlation (a burst starts after 1.125 % of delivered packets and
// continues with 26 %), delay 50 +- 20 ms. 2 x 4000 s: ~60 false stops aimed (measured 58; 116 with
// the burst start probability halved).
TEST(LivenessCalibration, LteLikeBurstsFalseStopAsOftenAsTheModelAims) {
  const Link lte{0.01125, 0.26125, 50000.0, 20000.0};
  Outcome total;
  for (uint64_t seed = 1; seed <= 2; ++seed) {
    const Outcome o = drive(lte, 20000, 4000.0, seed);
    total.aimed += o.aimed;
    total.measured += o.measured;
  }
  ASSERT_GT(total.aimed, 40.0);
  const double ratio = static_cast<double>(total.measured) / total.aimed;
  EXPECT_GT(ratio, 0.6) << total.measured << " false stops, aimed " << total.aimed;
  EXPECT_LT(ratio, 1.4) << total.measured << " false stops, aimed " << total.aimed;
}

}  // namespace
}  // namespace fogbot::edge
