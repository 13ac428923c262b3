#include "sim/network/impairment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

namespace fogbot::netsim {
namespace {

constexpr int kPackets = 100'000;
constexpr int64_t kSpacingUs = 1000;  // one datagram a millisecond, far below any rate limit

struct Moments {
  double mean;
  double stddev;
  double min;
};

// Sends kPackets datagrams, one per kSpacingUs, and returns the moments of the one-way delay in ms
// of every delivered copy.
Moments delay_moments(const Profile& profile, uint64_t seed, int packets = kPackets) {
  Impairment link(profile, seed);
  double sum = 0, sum_sq = 0, min = std::numeric_limits<double>::infinity();
  int n = 0;
  for (int i = 0; i < packets; ++i) {
    int64_t now_us = i * kSpacingUs;
    auto fate = link.on_send(now_us, 100);
    for (int c = 0; c < fate.copies; ++c) {
      double d_ms = static_cast<double>(fate.deliver_us[static_cast<std::size_t>(c)] - now_us) / 1000.0;
      sum += d_ms;
      sum_sq += d_ms * d_ms;
      min = std::min(min, d_ms);
      ++n;
    }
  }
  double mean = sum / n;
  return {mean, std::sqrt(sum_sq / n - mean * mean), min};
}

// Loss events as a 0/1 sequence, one entry per datagram.
std::vector<bool> loss_sequence(const Profile& profile, uint64_t seed, int packets = kPackets) {
  Impairment link(profile, seed);
  std::vector<bool> lost;
  lost.reserve(static_cast<std::size_t>(packets));
  for (int i = 0; i < packets; ++i) lost.push_back(link.on_send(i * kSpacingUs, 100).copies == 0);
  return lost;
}

double mean_burst_length(const std::vector<bool>& lost) {
  int bursts = 0, lost_count = 0;
  for (std::size_t i = 0; i < lost.size(); ++i) {
    if (!lost[i]) continue;
    ++lost_count;
    if (i == 0 || !lost[i - 1]) ++bursts;
  }
  return bursts == 0 ? 0.0 : static_cast<double>(lost_count) / bursts;
}

double fraction(const std::vector<bool>& v) {
  double n = 0;
  for (bool b : v) n += b ? 1 : 0;
  return n / static_cast<double>(v.size());
}

// ---- delay ----------------------------------------------------------------------------------

TEST(ImpairmentDelay, NoImpairmentDeliversAtOnce) {
  Impairment link(Profile{}, 3);
  for (int i = 0; i < 1000; ++i) {
    auto fate = link.on_send(i * 10, 1500);
    ASSERT_EQ(fate.copies, 1);
    EXPECT_EQ(fate.deliver_us[0], i * 10);  // zero delay, no rate limit
    EXPECT_EQ(fate.deliver_us[1], 0);
  }
  EXPECT_EQ(link.stats().sent, 1000u);
  EXPECT_EQ(link.stats().delivered, 1000u);
}

TEST(ImpairmentDelay, NormalMeanAndJitterWithinTwoPercent) {
  // delay 50 ms, sigma 10 ms: the sample mean over 100k has standard error 10/sqrt(1e5) = 0.03 ms;
  // clamping at 0 cuts 5 sigma below the mean, negligible.
  Profile p;
  p.delay_ms = 50;
  p.jitter_ms = 10;
  p.distribution = Distribution::normal;
  auto m = delay_moments(p, 42);
  EXPECT_NEAR(m.mean, 50.0, 0.5);
  EXPECT_NEAR(m.stddev, 10.0, 0.2);
}

TEST(ImpairmentDelay, UniformSpansPlusMinusJitter) {
  // Uniform on [40, 60] ms: mean 50, standard deviation 10 / sqrt(3) = 5.77 ms, minimum >= 40.
  Profile p;
  p.delay_ms = 50;
  p.jitter_ms = 10;
  p.distribution = Distribution::uniform;
  auto m = delay_moments(p, 7);
  EXPECT_NEAR(m.mean, 50.0, 0.5);
  EXPECT_NEAR(m.stddev, 10.0 / std::sqrt(3.0), 0.12);
  EXPECT_GE(m.min, 40.0 - 0.001);
}

TEST(ImpairmentDelay, ParetoKeepsMeanAndSpreadWithALongRightTail) {
  // Shifted Pareto (shape 5) standardised: mean 150, sigma 60 ms; its lowest value is
  // 150 - 60 * 0.25 / sqrt(5/48) = 150 - 46.5 = 103.5 ms, while the tail reaches far above +3 sigma.
  Profile p;
  p.delay_ms = 150;
  p.jitter_ms = 60;
  p.distribution = Distribution::pareto;
  auto m = delay_moments(p, 11);
  EXPECT_NEAR(m.mean, 150.0, 1.5);
  EXPECT_NEAR(m.stddev, 60.0, 3.0);  // 5 %: the heavy tail converges more slowly
  EXPECT_GE(m.min, 103.4);

  Impairment link(p, 11);
  int above_3_sigma = 0;
  for (int i = 0; i < kPackets; ++i) {
    auto fate = link.on_send(i * kSpacingUs, 100);
    if (fate.deliver_us[0] - i * kSpacingUs > (150 + 3 * 60) * 1000) ++above_3_sigma;
  }
  // A normal has 0.13 % above +3 sigma (130 of 100k); Pareto(5) has P(x > 1 + 3*0.3227) = 1.97^-5 = 3.4 %.
  EXPECT_GT(above_3_sigma, 1000);
}

TEST(ImpairmentDelay, ParetoNormalKeepsMeanAndSpread) {
  Profile p;
  p.delay_ms = 100;
  p.jitter_ms = 20;
  p.distribution = Distribution::paretonormal;
  auto m = delay_moments(p, 5);
  EXPECT_NEAR(m.mean, 100.0, 1.0);
  EXPECT_NEAR(m.stddev, 20.0, 1.0);
}

TEST(ImpairmentDelay, ClampsAtZero) {
  // delay 1 ms, sigma 10 ms: about 46 % of samples would be negative; all are clamped to 0 delay.
  Profile p;
  p.delay_ms = 1;
  p.jitter_ms = 10;
  auto m = delay_moments(p, 9, 10'000);
  EXPECT_DOUBLE_EQ(m.min, 0.0);
  EXPECT_GT(m.mean, 1.0);  // clamping moves the mean up
}

TEST(ImpairmentDelay, JitterReordersLikeNetem) {
  // 1 ms spacing, sigma 10 ms: consecutive delays differ by N(0, 14 ms), so most packets overtake
  // or are overtaken; without jitter none is.
  Profile p;
  p.delay_ms = 50;
  p.jitter_ms = 10;
  Impairment jittery(p, 1);
  p.jitter_ms = 0;
  Impairment steady(p, 1);
  for (int i = 0; i < 10'000; ++i) {
    jittery.on_send(i * kSpacingUs, 100);
    steady.on_send(i * kSpacingUs, 100);
  }
  EXPECT_GT(jittery.stats().out_of_order, 5'000u);
  EXPECT_EQ(steady.stats().out_of_order, 0u);
  EXPECT_EQ(jittery.stats().reordered, 0u);  // netem's "reordered" means the reorder rule only
}

// ---- determinism ----------------------------------------------------------------------------

TEST(ImpairmentSeed, SameSeedSameFatesOtherSeedOtherFates) {
  Profile p = preset("lte-bad");
  p.duplicate_pct = 5;
  Impairment a(p, 1234), b(p, 1234), c(p, 1235);
  int differences = 0;
  for (int i = 0; i < 5000; ++i) {
    auto fa = a.on_send(i * 20'000, 200);
    auto fb = b.on_send(i * 20'000, 200);
    auto fc = c.on_send(i * 20'000, 200);
    ASSERT_EQ(fa.copies, fb.copies);
    ASSERT_EQ(fa.deliver_us, fb.deliver_us);
    if (fa.copies != fc.copies || fa.deliver_us != fc.deliver_us) ++differences;
  }
  EXPECT_GT(differences, 4000);  // almost every delay differs with another seed
}

// ---- loss -----------------------------------------------------------------------------------

TEST(ImpairmentLoss, IndependentLossRate) {
  // p = 10 %: standard error sqrt(0.1 * 0.9 / 1e5) = 0.095 %, so +-0.3 % is over 3 sigma.
  Profile p;
  p.loss_pct = 10;
  auto lost = loss_sequence(p, 17);
  EXPECT_NEAR(fraction(lost), 0.10, 0.003);
  // Independent losses: mean burst 1 / (1 - p) = 1.111 packets.
  EXPECT_NEAR(mean_burst_length(lost), 1.0 / 0.9, 0.03);
}

TEST(ImpairmentLoss, CorrelationKeepsTheRateAndLengthensBursts) {
  // c = 50 %, p = 10 %: P(loss | lost) = 0.5 + 0.5 * 0.1 = 0.55, mean burst 1 / 0.45 = 2.22.
  Profile p;
  p.loss_pct = 10;
  p.loss_correlation_pct = 50;
  auto lost = loss_sequence(p, 19);
  EXPECT_NEAR(fraction(lost), 0.10, 0.006);  // correlated samples: wider band
  EXPECT_NEAR(mean_burst_length(lost), 1.0 / 0.45, 0.08);
}

TEST(ImpairmentLoss, AllOrNothing) {
  Profile p;
  p.loss_pct = 100;
  EXPECT_DOUBLE_EQ(fraction(loss_sequence(p, 1, 1000)), 1.0);
  p.loss_pct = 0;
  EXPECT_DOUBLE_EQ(fraction(loss_sequence(p, 1, 1000)), 0.0);
}

TEST(ImpairmentLoss, GilbertElliottRateAndBurstLength) {
  // p = 5 %, r = 25 %, 1-h = 100 %, 1-k = 0: loss iff in the bad state; stationary
  // p / (p + r) = 1/6 = 16.7 %, mean burst = mean bad stay = 1 / r = 4 packets.
  Profile p;
  p.gilbert_elliott = true;
  p.ge_p_pct = 5;
  p.ge_r_pct = 25;
  p.ge_h_pct = 100;
  p.ge_k_pct = 0;
  auto lost = loss_sequence(p, 23);
  EXPECT_NEAR(fraction(lost), 1.0 / 6.0, 0.01);
  EXPECT_NEAR(mean_burst_length(lost), 4.0, 0.15);
}

TEST(ImpairmentLoss, GilbertElliottWithPartialLossInBothStates) {
  // p = 10 %, r = 40 %: pi_bad = 0.1 / 0.5 = 0.2; loss = 0.2 * 50 % + 0.8 * 2 % = 11.6 %.
  Profile p;
  p.gilbert_elliott = true;
  p.ge_p_pct = 10;
  p.ge_r_pct = 40;
  p.ge_h_pct = 50;
  p.ge_k_pct = 2;
  EXPECT_NEAR(fraction(loss_sequence(p, 29)), 0.116, 0.006);
}

TEST(ImpairmentLoss, LteBadPresetLosesTenPercentInBursts) {
  // lte-bad: p / (p + r) = 10 %, mean burst 1 / r = 3.33 packets.
  auto lost = loss_sequence(preset("lte-bad"), 31);
  EXPECT_NEAR(fraction(lost), 0.10, 0.008);
  EXPECT_NEAR(mean_burst_length(lost), 1.0 / 0.3, 0.15);
}

// ---- duplication and reordering -------------------------------------------------------------

TEST(ImpairmentDuplicate, RateAndIndependentDelays) {
  // 5 % duplicates: standard error sqrt(0.05 * 0.95 / 1e5) = 0.07 %.
  Profile p;
  p.delay_ms = 20;
  p.jitter_ms = 5;
  p.duplicate_pct = 5;
  Impairment link(p, 37);
  int doubles = 0, same_time = 0;
  for (int i = 0; i < kPackets; ++i) {
    auto fate = link.on_send(i * kSpacingUs, 100);
    ASSERT_GE(fate.copies, 1);
    if (fate.copies == 2) {
      ++doubles;
      if (fate.deliver_us[0] == fate.deliver_us[1]) ++same_time;
    }
  }
  EXPECT_NEAR(doubles / static_cast<double>(kPackets), 0.05, 0.0025);
  EXPECT_EQ(link.stats().duplicated, static_cast<uint64_t>(doubles));
  EXPECT_LT(same_time, doubles / 20);  // each copy draws its own delay
}

TEST(ImpairmentReorder, ReorderedPacketsSkipTheDelay) {
  // 10 % go out at once (netem), the rest after exactly 100 ms.
  Profile p;
  p.delay_ms = 100;
  p.reorder_pct = 10;
  Impairment link(p, 41);
  int immediate = 0;
  for (int i = 0; i < kPackets; ++i) {
    auto fate = link.on_send(i * kSpacingUs, 100);
    ASSERT_EQ(fate.copies, 1);
    int64_t delay_us = fate.deliver_us[0] - i * kSpacingUs;
    ASSERT_TRUE(delay_us == 0 || delay_us == 100'000) << delay_us;
    if (delay_us == 0) ++immediate;
  }
  EXPECT_NEAR(immediate / static_cast<double>(kPackets), 0.10, 0.003);
  EXPECT_EQ(link.stats().reordered, static_cast<uint64_t>(immediate));
  // Every immediate packet overtakes the ~100 packets sent in the previous 100 ms.
  EXPECT_GE(link.stats().out_of_order, static_cast<uint64_t>(immediate) - 100);
}

// ---- rate limit -----------------------------------------------------------------------------

TEST(ImpairmentRate, SerialisationSpacesDeliveries) {
  // 1000 kbit/s, 125 B = 1000 bit: 1 ms on the wire each. Ten sent at t = 0 arrive at 1, 2, ... 10 ms
  // plus the 5 ms propagation delay.
  Profile p;
  p.delay_ms = 5;
  p.rate_kbps = 1000;
  Impairment link(p, 43);
  for (int i = 0; i < 10; ++i) {
    auto fate = link.on_send(0, 125);
    ASSERT_EQ(fate.copies, 1);
    EXPECT_EQ(fate.deliver_us[0], (i + 1) * 1000 + 5000);
  }
}

TEST(ImpairmentRate, ThroughputEqualsTheRateUnderOverload) {
  // Offer 2 Mbit/s (125 B every 0.5 ms) to a 1 Mbit/s link for 10 s with a 100-packet queue:
  // 20000 offered, about 10000 + 100 delivered, the rest dropped at the queue; the delivered
  // throughput is 1000 bit per ms = 1 Mbit/s.
  Profile p;
  p.rate_kbps = 1000;
  p.queue_limit_packets = 100;
  Impairment link(p, 47);
  int64_t last_delivery_us = 0;
  uint64_t delivered = 0;
  for (int i = 0; i < 20'000; ++i) {
    auto fate = link.on_send(i * 500, 125);
    if (fate.copies == 1) {
      ++delivered;
      last_delivery_us = fate.deliver_us[0];
    }
  }
  auto s = link.stats();
  EXPECT_EQ(s.delivered, delivered);
  EXPECT_NEAR(static_cast<double>(delivered), 10'100.0, 5.0);
  EXPECT_EQ(s.queue_drops + s.delivered, 20'000u);
  double kbps = static_cast<double>(delivered) * 1000.0 / (static_cast<double>(last_delivery_us) / 1000.0);
  EXPECT_NEAR(kbps, 1000.0, 10.0);
}

TEST(ImpairmentRate, UnderloadHasNoQueueDrops) {
  // 125 B every 2 ms on a 1 Mbit/s link: half loaded, each waits only its own 1 ms.
  Profile p;
  p.rate_kbps = 1000;
  p.queue_limit_packets = 2;
  Impairment link(p, 53);
  for (int i = 0; i < 10'000; ++i) {
    auto fate = link.on_send(i * 2000, 125);
    ASSERT_EQ(fate.copies, 1);
    EXPECT_EQ(fate.deliver_us[0], i * 2000 + 1000);
  }
  EXPECT_EQ(link.stats().queue_drops, 0u);
}

TEST(ImpairmentRate, QueueIsBounded) {
  // A burst of 5000 at one instant into a 1000-packet queue: 1000 accepted, 4000 dropped.
  Profile p;
  p.rate_kbps = 100;
  Impairment link(p, 59);
  for (int i = 0; i < 5000; ++i) link.on_send(0, 1000);
  EXPECT_EQ(link.stats().delivered, 1000u);
  EXPECT_EQ(link.stats().queue_drops, 4000u);
}

// ---- bookkeeping ----------------------------------------------------------------------------

TEST(ImpairmentStats, InvariantHoldsUnderEveryImpairmentAtOnce) {
  Profile p = parse_profile("delay=30,jitter=15,ge_p=5,ge_r=30,duplicate=10,reorder=5,rate=2000,queue=20");
  Impairment link(p, 61);
  for (int i = 0; i < 50'000; ++i) link.on_send(i * 300, 200);
  auto s = link.stats();
  EXPECT_EQ(s.sent, 50'000u);
  EXPECT_EQ(s.sent + s.duplicated, s.delivered + s.lost + s.queue_drops);
  EXPECT_GT(s.lost, 0u);
  EXPECT_GT(s.duplicated, 0u);
  EXPECT_GT(s.reordered, 0u);
  EXPECT_GT(s.queue_drops, 0u);  // 200 B every 0.3 ms = 5.3 Mbit/s offered to 2 Mbit/s
}

TEST(ImpairmentStats, ClockGoingBackwardsIsCountedAndClamped) {
  Profile p;
  p.delay_ms = 10;
  Impairment link(p, 67);
  link.on_send(1'000'000, 10);
  auto fate = link.on_send(500'000, 10);  // 0.5 s in the past: treated as 1 s
  EXPECT_EQ(fate.deliver_us[0], 1'010'000);
  EXPECT_EQ(link.stats().clock_regressions, 1u);
}

}  // namespace
}  // namespace fogbot::netsim
