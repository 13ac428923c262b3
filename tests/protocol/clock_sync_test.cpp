#include <gtest/gtest.h>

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

}  // namespace
}  // namespace fogbot::protocol
