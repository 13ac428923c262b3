#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <deque>
#include <random>
#include <vector>

#include "protocol/clock_sync.hpp"

namespace fogbot::protocol {
namespace {

TEST(ClockSync, SymmetricPathGivesExactOffset) {
  // Peer clock = ours + 5000 us; 100 us each way; the peer holds the ping 20 us.
  // t0 = 0, t1 = 0 + 100 + 5000 = 5100, t2 = 5120, t3 = 5120 - 5000 + 100 = 220.
  ClockSync c;
  ASSERT_TRUE(c.add(0, 5100, 5120, 220));
  EXPECT_EQ(c.offset_us(), 5000);
  EXPECT_EQ(c.last_rtt_us(), 200);  // 220 - 0 - (5120 - 5100)
  EXPECT_EQ(c.to_local(5100), 100);
}

TEST(ClockSync, KeepsTheSampleWithTheSmallestRoundTrip) {
  ClockSync c;
  // A queued sample: the reply sat 10 ms in a queue on the way back (offset error 5 ms).
  c.add(0, 5100, 5120, 10220);
  // A clean sample later.
  c.add(100000, 105100, 105120, 100220);
  EXPECT_EQ(c.min_rtt_us(), 200);
  EXPECT_EQ(c.offset_us(), 5000);
}

TEST(ClockSync, RejectsImpossibleSamples) {
  ClockSync c;
  EXPECT_FALSE(c.add(100, 0, 0, 50));  // reply before the ping
  EXPECT_FALSE(c.add(0, 10, 5, 100));  // peer sent before it received
  EXPECT_FALSE(c.valid());
}

TEST(ClockSync, SmoothedRoundTripFollowsRfc6298) {
  ClockSync c;
  c.add(0, 50, 50, 100);      // rtt 100: srtt 100, rttvar 50
  c.add(0, 100, 100, 200);    // rtt 200: rttvar = (3*50 + 100)/4 = 62, srtt = (7*100 + 200)/8 = 112
  EXPECT_EQ(c.smoothed_rtt_us(), 112);
  EXPECT_EQ(c.rtt_variation_us(), 62);
}

// One exchange with the given one-way delays; the peer holds the ping 1 ms. Times in us.
struct Path {
  std::int64_t offset_us;  // peer clock minus ours
  void exchange(ClockSync& c, std::int64_t t0, std::int64_t up_us, std::int64_t down_us) const {
    const std::int64_t t1 = t0 + up_us + offset_us;
    const std::int64_t t2 = t1 + 1000;
    const std::int64_t t3 = t2 - offset_us + down_us;
    ASSERT_TRUE(c.add(t0, t1, t2, t3));
  }
};

double percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

TEST(ClockSync, TheSlowerHalfOfTheSamplesDoesNotMoveTheOffset) {
  // 2 ms each way, but a third of the replies sat 100 to 300 ms in a queue on the way back: each of
  // those alone would put the offset off by 50 to 150 ms.
  const Path path{7'000'000};
  ClockSync c;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> queue_us(100'000, 300'000);
  for (int i = 0; i < 200; ++i) {
    path.exchange(c, i * 250'000, 2000, 2000 + (i % 3 == 2 ? queue_us(rng) : 0));
    EXPECT_NEAR(static_cast<double>(c.offset_us()), 7'000'000.0, 1.0) << "exchange " << i;
  }
  EXPECT_EQ(c.min_rtt_us(), 4000);
}

TEST(ClockSync, JitterUnderLteBadMovesTheOffsetLittle) {
  // netsim lte-bad: 150 +- 60 ms each way, independent, 10 % of the exchanges lost; pings at 4 Hz for
  // 10 minutes. The difference of the two directions' delays is what no round-trip filter can see; the
  // estimate from the single fastest of the last 16 samples (this class before) is computed alongside
  // on the same exchanges.
  const Path path{-2'500'000};
  ClockSync c;
  std::mt19937 rng(8001);
  std::normal_distribution<double> delay_us(150'000.0, 60'000.0);
  std::bernoulli_distribution lost(0.1);
  struct Old {
    std::int64_t rtt, offset;
  };
  std::deque<Old> last16;
  std::vector<double> error_ms, old_error_ms, step_ms;
  std::int64_t previous = 0;
  for (int i = 0; i < 2400; ++i) {
    if (lost(rng)) continue;
    const auto up = static_cast<std::int64_t>(std::max(1000.0, delay_us(rng)));
    const auto down = static_cast<std::int64_t>(std::max(1000.0, delay_us(rng)));
    path.exchange(c, i * 250'000LL, up, down);
    last16.push_back({up + down, (up - down) / 2});
    if (last16.size() > 16) last16.pop_front();
    if (i < 64) continue;  // the window fills in 16 s
    const Old fastest = *std::min_element(last16.begin(), last16.end(), [](const Old& a, const Old& b) { return a.rtt < b.rtt; });
    error_ms.push_back(std::abs(static_cast<double>(c.offset_us() - path.offset_us)) / 1000.0);
    old_error_ms.push_back(std::abs(static_cast<double>(fastest.offset)) / 1000.0);
    if (previous != 0) step_ms.push_back(std::abs(static_cast<double>(c.offset_us() - previous)) / 1000.0);
    previous = c.offset_us();
  }
  const double p90 = percentile(error_ms, 0.9), old_p90 = percentile(old_error_ms, 0.9);
  std::cout << "offset error p90 " << p90 << " ms (fastest of 16: " << old_p90 << " ms), p99 " << percentile(error_ms, 0.99)
            << " ms, largest step " << percentile(step_ms, 1.0) << " ms\n";
  EXPECT_LT(p90, 25.0);
  EXPECT_LT(p90, 0.5 * old_p90);
  EXPECT_LT(percentile(error_ms, 0.99), 35.0);
  EXPECT_LT(percentile(step_ms, 1.0), 40.0) << "the offset must not jump when the fastest sample ages out";
}

}  // namespace
}  // namespace fogbot::protocol
