#include "sim/emulator/emulated_robot.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace fogbot::sim {
namespace {

EmulatedRobotConfig config() {
  EmulatedRobotConfig c;
  c.robot_id = 100;
  c.epoch = 7;
  c.start_offset_us = 1'000;
  return c;
}

protocol::HelloAck ack(protocol::HelloResult r) { return protocol::HelloAck{r, 0, 3000}; }

protocol::Drive drive(std::uint64_t seq, float linear) {
  return protocol::Drive{protocol::CommandSource::teleop, true, 300, linear, 0.5F, 0.0F, seq, 0};
}

TEST(EmulatedRobot, RefusesBadConfiguration) {
  auto c = config();
  c.robot_id = 0;
  EXPECT_THROW(EmulatedRobot(c, 0), std::invalid_argument);
  c = config();
  c.telemetry_period_us = 0;
  EXPECT_THROW(EmulatedRobot(c, 0), std::invalid_argument);
  c = config();
  c.hello_retry_us = 999;
  EXPECT_THROW(EmulatedRobot(c, 0), std::invalid_argument);
  c = config();
  c.start_offset_us = -1;
  EXPECT_THROW(EmulatedRobot(c, 0), std::invalid_argument);
}

TEST(EmulatedRobot, SaysHelloAtItsOffsetThenEveryRetryUntilAccepted) {
  EmulatedRobot r(config(), 10'000);
  EXPECT_FALSE(r.tick(10'999));  // start 10 000 + offset 1 000
  const auto first = r.tick(11'000);
  ASSERT_TRUE(first);
  const auto* hello = std::get_if<protocol::Hello>(&*first);
  ASSERT_NE(hello, nullptr);
  EXPECT_EQ(hello->role, protocol::PeerRole::robot);
  EXPECT_EQ(hello->epoch, 7U);
  EXPECT_FALSE(r.tick(510'999));  // 11 000 + 500 000 retry
  EXPECT_TRUE(r.tick(511'000));
  EXPECT_EQ(r.counters().hellos_sent, 2U);
  EXPECT_EQ(r.state(), EmulatedRobotState::hello_pending);
}

TEST(EmulatedRobot, AcceptedSendsTelemetryAtItsPeriodWithoutBursts) {
  EmulatedRobot r(config(), 0);
  ASSERT_TRUE(r.tick(1'000));
  EXPECT_FALSE(r.on_message(ack(protocol::HelloResult::accepted), 0, 2'000));
  EXPECT_EQ(r.state(), EmulatedRobotState::accepted);
  // The first telemetry at the first tick after the ack, then every 100 ms: 2 000, 102 000, 202 000.
  ASSERT_TRUE(r.tick(2'000));
  EXPECT_TRUE(std::holds_alternative<protocol::Telemetry>(*r.tick(102'000)));
  EXPECT_FALSE(r.tick(150'000));
  EXPECT_TRUE(r.tick(202'000));
  // A tick 1 s late sends one telemetry, not ten, and the schedule restarts: next at 1 302 000.
  EXPECT_TRUE(r.tick(1'202'000));
  EXPECT_EQ(r.counters().telemetry_late, 1U);
  EXPECT_FALSE(r.tick(1'301'999));
  EXPECT_TRUE(r.tick(1'302'000));
  EXPECT_EQ(r.counters().telemetry_sent, 5U);
  EXPECT_EQ(r.counters().hellos_sent, 1U);
}

TEST(EmulatedRobot, ARefusalIsKeptWithItsReasonAndHellosGoOn) {
  EmulatedRobot r(config(), 0);
  ASSERT_TRUE(r.tick(1'000));
  r.on_message(ack(protocol::HelloResult::full), 0, 2'000);
  EXPECT_EQ(r.state(), EmulatedRobotState::refused);
  ASSERT_TRUE(r.last_refusal());
  EXPECT_EQ(*r.last_refusal(), protocol::HelloResult::full);
  EXPECT_EQ(r.counters().hello_results[static_cast<std::size_t>(protocol::HelloResult::full)], 1U);
  // A full node may have room later: the hello is retried at 1 000 + 500 000, and no telemetry goes.
  const auto next = r.tick(501'000);
  ASSERT_TRUE(next);
  EXPECT_TRUE(std::holds_alternative<protocol::Hello>(*next));
  r.on_message(ack(protocol::HelloResult::accepted), 0, 502'000);
  EXPECT_EQ(r.state(), EmulatedRobotState::accepted);
  // A late refusal of a session already up changes nothing.
  r.on_message(ack(protocol::HelloResult::full), 0, 503'000);
  EXPECT_EQ(r.state(), EmulatedRobotState::accepted);
}

TEST(EmulatedRobot, AnswersPingsWithTheirTimes) {
  EmulatedRobot r(config(), 0);
  const auto pong = r.on_message(protocol::Ping{42}, 5'000, 6'000);
  ASSERT_TRUE(pong);
  const auto* p = std::get_if<protocol::Pong>(&*pong);
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->ping_id, 42U);
  EXPECT_EQ(p->ping_send_time_us, 5'000);
  EXPECT_EQ(p->ping_recv_time_us, 6'000);
}

TEST(EmulatedRobot, KeepsBooksOnDrivesAndEchoesTheLastInItsTelemetry) {
  EmulatedRobot r(config(), 0);
  ASSERT_TRUE(r.tick(1'000));
  r.on_message(ack(protocol::HelloResult::accepted), 0, 1'000);
  r.on_message(drive(1, 0.1F), 0, 2'000);
  r.on_message(drive(4, 0.2F), 0, 3'000);  // 2 and 3 skipped: 2 gaps
  r.on_message(drive(3, 0.9F), 0, 4'000);  // late: out of order, not echoed
  r.on_message(drive(4, 0.9F), 0, 4'500);  // duplicate: out of order
  EXPECT_EQ(r.counters().drives, 4U);
  EXPECT_EQ(r.counters().drive_seq_gaps, 2U);
  EXPECT_EQ(r.counters().drives_out_of_order, 2U);
  const auto t = r.tick(5'000);
  ASSERT_TRUE(t);
  const auto& tel = std::get<protocol::Telemetry>(*t);
  EXPECT_FLOAT_EQ(tel.setpoint_linear_mps, 0.2F);
  EXPECT_EQ(tel.liveness_state, protocol::LivenessState::active);
  EXPECT_EQ(tel.teleop.received, 4U);
  EXPECT_EQ(tel.teleop.lost, 2U);
  // 300 ms after the last drive (at 3 000) its ttl has passed: 302 ms at 305 000: no echo.
  r.tick(105'000);
  r.tick(205'000);
  const auto old = r.tick(305'000);
  ASSERT_TRUE(old);
  EXPECT_EQ(std::get<protocol::Telemetry>(*old).liveness_state, protocol::LivenessState::stopped);
}

TEST(EmulatedRobot, CountsAndDropsMessagesARobotDoesNotExpect) {
  EmulatedRobot r(config(), 0);
  EXPECT_FALSE(r.on_message(protocol::Telemetry{}, 0, 0));
  EXPECT_FALSE(r.on_message(protocol::ListRequest{}, 0, 0));
  EXPECT_EQ(r.counters().ignored, 2U);
  EXPECT_EQ(r.state(), EmulatedRobotState::hello_pending);
}

}  // namespace
}  // namespace fogbot::sim
