// PingSchedule: every session once a ping period, a few per service tick, round robin by id.
#include "server/ping_schedule.hpp"

#include <map>
#include <stdexcept>

#include <gtest/gtest.h>

namespace fogbot::server {
namespace {

constexpr std::int64_t kPeriodUs = 250'000;
constexpr std::int64_t kTickUs = 5'000;

std::map<std::uint32_t, Session> sessions(std::uint32_t n) {
  std::map<std::uint32_t, Session> out;
  for (std::uint32_t id = 1; id <= n; ++id) out[id].id = id;
  return out;
}

TEST(PingSchedule, ABadPeriodIsRefused) {
  EXPECT_THROW(PingSchedule(0), std::invalid_argument);
  EXPECT_THROW(PingSchedule(-1), std::invalid_argument);
}

TEST(PingSchedule, FourHundredSessionsAreSpreadOverThePeriodInIdOrder) {
  // 400 sessions * 5 ms / 250 ms = 8 pings a tick; 50 ticks ping each session exactly once.
  const auto all = sessions(400);
  PingSchedule schedule(kPeriodUs);
  Outbox out;
  std::int64_t now = 1'000'000;
  schedule.on_tick(now, all, out);
  EXPECT_TRUE(out.messages.empty());  // the first tick only starts the count
  std::map<std::uint32_t, int> pinged;
  std::uint32_t expected_id = 1;
  for (int tick = 0; tick < 50; ++tick) {
    now += kTickUs;
    out.clear();
    schedule.on_tick(now, all, out);
    ASSERT_EQ(out.messages.size(), 8u) << "tick " << tick;
    for (const Outgoing& o : out.messages) {
      EXPECT_EQ(o.peer_id, expected_id++);
      EXPECT_EQ(std::get<protocol::Ping>(o.message).ping_id, 0u);  // the first round
      ++pinged[o.peer_id];
    }
  }
  EXPECT_EQ(pinged.size(), 400u);
  // The next round starts again at the lowest id, with the next ping id.
  out.clear();
  schedule.on_tick(now + kTickUs, all, out);
  ASSERT_FALSE(out.messages.empty());
  EXPECT_EQ(out.messages[0], (Outgoing{1, protocol::Ping{1}}));
}

TEST(PingSchedule, AStallOwesAtMostOneRound) {
  // 10 sessions and a 1 s stall: 10 * 1 s / 250 ms = 40 pings owed, capped at one round of 10.
  const auto all = sessions(10);
  PingSchedule schedule(kPeriodUs);
  Outbox out;
  schedule.on_tick(0, all, out);
  schedule.on_tick(1'000'000, all, out);
  EXPECT_EQ(out.messages.size(), 10u);
}

TEST(PingSchedule, AFewSessionsArePingedOnceAPeriod) {
  // 2 sessions, a 320 ms period: 2 * 5 ms / 320 ms = 1/32 of a ping a tick (exact in binary), so one
  // ping every 32 ticks (160 ms), alternating; 128 ticks are two periods, each session twice.
  const auto all = sessions(2);
  PingSchedule schedule(320'000);
  Outbox out;
  std::int64_t now = 0;
  schedule.on_tick(now, all, out);
  for (int tick = 1; tick <= 128; ++tick) {
    schedule.on_tick(now += kTickUs, all, out);
    EXPECT_EQ(out.messages.size(), static_cast<std::size_t>(tick / 32)) << "tick " << tick;
  }
  ASSERT_EQ(out.messages.size(), 4u);
  EXPECT_EQ(out.messages[0].peer_id, 1u);
  EXPECT_EQ(out.messages[1].peer_id, 2u);
  EXPECT_EQ(out.messages[2].peer_id, 1u);
  EXPECT_EQ(out.messages[3].peer_id, 2u);
}

TEST(PingSchedule, NoSessionsNoPings) {
  PingSchedule schedule(kPeriodUs);
  Outbox out;
  schedule.on_tick(0, {}, out);
  schedule.on_tick(10'000'000, {}, out);
  EXPECT_TRUE(out.messages.empty());
}

}  // namespace
}  // namespace fogbot::server
