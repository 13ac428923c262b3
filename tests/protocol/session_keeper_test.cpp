#include <gtest/gtest.h>

#include <stdexcept>

#include "protocol/session_keeper.hpp"

namespace fogbot::protocol {
namespace {

using Change = SessionKeeper::Change;

SessionKeeperConfig config() {
  SessionKeeperConfig c;
  c.hello_period_us = 500'000;
  c.ping_period_us = 250'000;
  c.silence_us = 1'000'000;
  return c;
}

const Hello kHello{PeerRole::robot, 0, "edge-7"};

TEST(SessionKeeper, SaysHelloAtOnceAndEveryPeriodUntilAccepted) {
  SessionKeeper k(config(), kHello, 0);
  auto due = k.tick(0);
  ASSERT_TRUE(due.hello.has_value());
  EXPECT_EQ(*due.hello, kHello);
  ASSERT_TRUE(due.ping.has_value());
  EXPECT_EQ(due.ping->ping_id, 1u);
  EXPECT_FALSE(k.tick(499'999).hello.has_value());  // one hello a period
  EXPECT_TRUE(k.tick(500'000).hello.has_value());
  k.on_datagram(600'000);
  EXPECT_EQ(k.on_hello_ack(HelloAck{HelloResult::accepted, 0, 3000}), Change::accepted);
  EXPECT_TRUE(k.registered());
  EXPECT_FALSE(k.tick(1'000'000).hello.has_value());  // registered: no more hellos
}

TEST(SessionKeeper, PingsEveryPeriodWithRisingIdsRegisteredOrNot) {
  SessionKeeper k(config(), kHello, 0);
  EXPECT_EQ(k.tick(0).ping->ping_id, 1u);
  EXPECT_FALSE(k.tick(249'999).ping.has_value());
  EXPECT_EQ(k.tick(250'000).ping->ping_id, 2u);
  EXPECT_EQ(k.tick(500'000).ping->ping_id, 3u);
  EXPECT_EQ(k.last_ping_id(), 3u);
}

TEST(SessionKeeper, ARefusalIsReportedOnceAndHellosGoOn) {
  SessionKeeper k(config(), kHello, 0);
  k.tick(0);
  EXPECT_EQ(k.on_hello_ack(HelloAck{HelloResult::accepted, 0, 0}), Change::accepted);
  EXPECT_EQ(k.on_hello_ack(HelloAck{HelloResult::not_allowed, 0, 0}), Change::refused);
  EXPECT_EQ(k.last_result(), HelloResult::not_allowed);
  EXPECT_EQ(k.on_hello_ack(HelloAck{HelloResult::not_allowed, 0, 0}), Change::none);
  EXPECT_FALSE(k.registered());
  EXPECT_TRUE(k.tick(500'000).hello.has_value());
}

TEST(SessionKeeper, ASilenceLongerThanTheLimitEndsTheSessionAndHellosStartAgain) {
  SessionKeeper k(config(), kHello, 0);
  k.tick(0);
  k.on_datagram(100'000);
  k.on_hello_ack(HelloAck{HelloResult::accepted, 0, 0});
  // Heard at 0.1 s; the limit is 1 s: at 1.1 s still hearing, at 1.100001 s silent.
  EXPECT_EQ(k.tick(1'100'000).change, Change::none);
  EXPECT_TRUE(k.registered());
  const auto due = k.tick(1'100'001);
  EXPECT_EQ(due.change, Change::went_silent);
  EXPECT_TRUE(due.hello.has_value());  // at once, not a hello period later
  EXPECT_FALSE(k.registered());
  EXPECT_FALSE(k.hearing());
  EXPECT_EQ(k.tick(1'200'000).change, Change::none);  // reported once
  EXPECT_EQ(k.on_datagram(1'300'000), Change::heard_again);
  EXPECT_EQ(k.on_datagram(1'310'000), Change::none);
  EXPECT_TRUE(k.hearing());
  EXPECT_FALSE(k.registered());  // heard is not accepted: that takes a hello ack
}

TEST(SessionKeeper, PongsFeedTheClock) {
  SessionKeeper k(config(), kHello, 0);
  EXPECT_FALSE(k.clock().valid());
  // Ping sent at 1000 (ours), received at 5600 (peer), pong sent at 5700 (peer), received at 2200:
  // round trip (2200 - 1000) - (5700 - 5600) = 1100 us; offset ((5600 - 1000) + (5700 - 2200)) / 2 = 4050.
  EXPECT_TRUE(k.on_pong(Pong{1, 1000, 5600}, 5700, 2200));
  EXPECT_TRUE(k.clock().valid());
  EXPECT_EQ(k.clock().last_rtt_us(), 1100);
  EXPECT_EQ(k.clock().offset_us(), 4050);
}

TEST(SessionKeeper, ResetForgetsTheRegistration) {
  SessionKeeper k(config(), kHello, 0);
  k.tick(0);
  k.on_hello_ack(HelloAck{HelloResult::accepted, 0, 0});
  k.reset(300'000);
  EXPECT_FALSE(k.registered());
  EXPECT_TRUE(k.tick(300'000).hello.has_value());
}

TEST(SessionKeeper, MoveToAnotherNodeStartsTheSessionAndTheClockOver) {
  SessionKeeper k(config(), kHello, 0);
  k.tick(0);
  k.on_datagram(10'000);
  k.on_hello_ack(HelloAck{HelloResult::accepted, 0, 0});
  ASSERT_TRUE(k.on_pong(Pong{1, 1000, 5600}, 5700, 2200));
  const Hello next{PeerRole::robot, 0, "edge-7", 43};
  k.move_to(next, 2'000'000);
  EXPECT_FALSE(k.registered());
  EXPECT_FALSE(k.clock().valid());  // the old node's offset says nothing of the new node's clock
  EXPECT_FALSE(k.last_result().has_value());
  const auto due = k.tick(2'000'000);
  ASSERT_TRUE(due.hello.has_value());
  EXPECT_EQ(*due.hello, next);  // the new hello, with its epoch
  EXPECT_TRUE(due.ping.has_value());
  // Not heard from the new node yet: no silence is reported for it (the rotation decides), and its
  // first datagram is "heard again", so that the edge's link comes back up through the usual path.
  EXPECT_EQ(k.tick(5'000'000).change, Change::none);
  EXPECT_EQ(k.on_datagram(5'100'000), Change::heard_again);
}

TEST(SessionKeeper, RefusesAConfigurationWhereOneLostPongWouldLookLikeSilence) {
  auto c = config();
  c.silence_us = 400'000;  // under two ping periods
  EXPECT_THROW(SessionKeeper(c, kHello, 0), std::invalid_argument);
  c = config();
  c.hello_period_us = 0;
  EXPECT_THROW(SessionKeeper(c, kHello, 0), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::protocol
