// The payloads: exact round trips, the byte offsets of docs/balancer_link.md, and the refusals of
// non-finite floats, unknown enumerations and wrong lengths.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstring>
#include <limits>

#include "fogbot_link/messages.h"
#include "tests/firmware/link_test_support.hpp"

namespace fogbot::link_test {
namespace {

void put_float(std::uint8_t* at, float v) { std::memcpy(at, &v, 4); }  // little-endian host

TEST(LinkMessages, CommandRoundTripAndOffsets) {
  const fogbot_link_command m{0.25F, -1.5F, 0.3F, FOGBOT_LINK_ARM_DISCO, 0xA1B2C3D4u};
  std::uint8_t p[FOGBOT_LINK_COMMAND_BYTES];
  fogbot_link_pack_command(&m, p);
  EXPECT_EQ(p[12], FOGBOT_LINK_ARM_DISCO);  // after three floats
  EXPECT_EQ(p[13], 0xD4);                   // arm_seq, little-endian
  EXPECT_EQ(p[16], 0xA1);
  fogbot_link_command back{};
  ASSERT_TRUE(fogbot_link_unpack_command(p, sizeof p, &back));
  EXPECT_EQ(back.linear_mps, m.linear_mps);
  EXPECT_EQ(back.yaw_rate_radps, m.yaw_rate_radps);
  EXPECT_EQ(back.height_m, m.height_m);
  EXPECT_EQ(back.arm_action, m.arm_action);
  EXPECT_EQ(back.arm_seq, m.arm_seq);
}

TEST(LinkMessages, StateRoundTripAndOffsets) {
  const fogbot_link_state m = valid_state();
  std::uint8_t p[FOGBOT_LINK_STATE_BYTES];
  fogbot_link_pack_state(&m, p);
  // time 0..3, eight floats 4..35, fell 36, box_grasped 37, arm_phase 38, command_state 39, seq 40..41
  EXPECT_EQ(p[37], 1);
  EXPECT_EQ(p[38], FOGBOT_LINK_PHASE_HOLDING);
  EXPECT_EQ(p[39], FOGBOT_LINK_COMMAND_FRESH);
  EXPECT_EQ(p[40], 0x02);
  EXPECT_EQ(p[41], 0x01);
  fogbot_link_state back{};
  ASSERT_TRUE(fogbot_link_unpack_state(p, sizeof p, &back));
  EXPECT_EQ(back.controller_time_us, m.controller_time_us);
  EXPECT_EQ(back.odom_heading_rad, m.odom_heading_rad);
  EXPECT_EQ(back.lean_rad, m.lean_rad);
  EXPECT_EQ(back.box_grasped, 1);
  EXPECT_EQ(back.command_seq, 0x0102);
}

TEST(LinkMessages, StatsRoundTrip) {
  const fogbot_link_stats m{1, 2, 3, 4, 5, 6, 7};
  std::uint8_t p[FOGBOT_LINK_STATS_BYTES];
  fogbot_link_pack_stats(&m, p);
  fogbot_link_stats back{};
  ASSERT_TRUE(fogbot_link_unpack_stats(p, sizeof p, &back));
  EXPECT_EQ(back.frames, 1u);
  EXPECT_EQ(back.commands_rejected, 7u);
  EXPECT_FALSE(fogbot_link_unpack_stats(p, sizeof p - 1, &back));
}

TEST(LinkMessages, NonFiniteFloatsAreRefusedInEveryPosition) {
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                    -std::numeric_limits<float>::infinity()}) {
    for (std::size_t at = 0; at < 12; at += 4) {
      std::uint8_t p[FOGBOT_LINK_COMMAND_BYTES];
      const fogbot_link_command m{};
      fogbot_link_pack_command(&m, p);
      put_float(p + at, bad);
      fogbot_link_command out{};
      EXPECT_FALSE(fogbot_link_unpack_command(p, sizeof p, &out)) << at;
    }
    for (std::size_t at = 4; at < 36; at += 4) {
      std::uint8_t p[FOGBOT_LINK_STATE_BYTES];
      const fogbot_link_state m = valid_state();
      fogbot_link_pack_state(&m, p);
      put_float(p + at, bad);
      fogbot_link_state out{};
      EXPECT_FALSE(fogbot_link_unpack_state(p, sizeof p, &out)) << at;
    }
  }
}

TEST(LinkMessages, OutOfRangeEnumerationsAndWrongLengthsAreRefused) {
  std::uint8_t c[FOGBOT_LINK_COMMAND_BYTES];
  const fogbot_link_command m{0, 0, 0.3F, FOGBOT_LINK_ARM_LAST, 1};
  fogbot_link_pack_command(&m, c);
  fogbot_link_command out{};
  EXPECT_TRUE(fogbot_link_unpack_command(c, sizeof c, &out));
  c[12] = FOGBOT_LINK_ARM_LAST + 1;
  EXPECT_FALSE(fogbot_link_unpack_command(c, sizeof c, &out));
  EXPECT_FALSE(fogbot_link_unpack_command(c, sizeof c - 1, &out));

  const fogbot_link_state s = valid_state();
  fogbot_link_state so{};
  for (std::size_t at : {36u, 37u}) {  // fell, box_grasped: 0 or 1
    std::uint8_t p[FOGBOT_LINK_STATE_BYTES];
    fogbot_link_pack_state(&s, p);
    p[at] = 2;
    EXPECT_FALSE(fogbot_link_unpack_state(p, sizeof p, &so)) << at;
  }
  std::uint8_t p[FOGBOT_LINK_STATE_BYTES];
  fogbot_link_pack_state(&s, p);
  p[38] = FOGBOT_LINK_PHASE_LAST + 1;
  EXPECT_FALSE(fogbot_link_unpack_state(p, sizeof p, &so));
  fogbot_link_pack_state(&s, p);
  p[39] = FOGBOT_LINK_COMMAND_LAST + 1;
  EXPECT_FALSE(fogbot_link_unpack_state(p, sizeof p, &so));
  EXPECT_FALSE(fogbot_link_unpack_state(p, sizeof p - 1, &so));
}

TEST(LinkMessages, FinitenessFromTheBits) {
  EXPECT_TRUE(fogbot_link_is_finite(0.0F));
  EXPECT_TRUE(fogbot_link_is_finite(-std::numeric_limits<float>::max()));
  EXPECT_TRUE(fogbot_link_is_finite(std::numeric_limits<float>::denorm_min()));
  EXPECT_FALSE(fogbot_link_is_finite(std::numeric_limits<float>::infinity()));
  EXPECT_FALSE(fogbot_link_is_finite(std::numeric_limits<float>::quiet_NaN()));
}

}  // namespace
}  // namespace fogbot::link_test
