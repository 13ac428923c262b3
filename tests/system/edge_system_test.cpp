// The edge agent judged through the real programs: fogbot-server and fogbot-edge (simulated robot) on
// 127.0.0.1, commands sent through the protocol by an in-test operator.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>

#include "tests/system/system_support.hpp"

namespace fogbot::systest {
namespace {

constexpr auto kStopped = protocol::LivenessState::stopped;
constexpr auto kEstopped = protocol::LivenessState::estopped;

class EdgeSystem : public ::testing::Test {
 protected:
  System sys{::testing::UnitTest::GetInstance()->current_test_info()->name()};
  std::unique_ptr<TestOperator> op;

  void SetUp() override {
    sys.start_server();
    sys.start_edge("empty");
    op = std::make_unique<TestOperator>(sys.keys.op, sys.server_addr, 100);
    ASSERT_TRUE(op->run_until([&] { return op->accepted() && op->synced() && op->telemetry_count() > 5; }, 10s))
        << sys.logs();
  }
  double speed() const { return op->telemetry() ? op->telemetry()->linear_mps : NAN; }
  double setpoint() const { return op->telemetry() ? op->telemetry()->setpoint_linear_mps : NAN; }
};

TEST_F(EdgeSystem, DrivesAndStopsOnExplicitStop) {
  op->hold(0.3F, 0.0F);
  // 0.3 m/s at 1 m/s^2 with jerk limits is reached in well under 2 s; the wheels follow the set-point.
  ASSERT_TRUE(op->run_until([&] { return speed() > 0.2; }, 5s)) << "robot never moved\n" << sys.logs();
  op->explicit_stop();
  // Decelerating from 0.3 m/s at 2 m/s^2 takes 0.15 s plus jerk build-up: the set-point is zero in 0.5 s.
  ASSERT_TRUE(op->run_until([&] { return setpoint() == 0.0 && op->telemetry()->liveness_state == kStopped; }, 2s));
  ASSERT_TRUE(op->run_until([&] { return std::abs(speed()) < 0.05; }, 3s));
  EXPECT_FALSE(op->telemetry()->fell);
  const auto report = sys.stop_edge();
  ASSERT_TRUE(report.is_object()) << sys.logs();
  EXPECT_FALSE(report["fell"].get<bool>());
  // On loopback the explicit stop starts the ramp within one 5 ms tick of its arrival (plus the
  // clock-offset error, well under 5 ms here): allow 25 ms on a loaded 2-core machine.
  ASSERT_TRUE(report["stops"].contains("explicit")) << report.dump(2);
  EXPECT_LT(report["stops"]["explicit"]["to_ramp_ms"]["max"].get<double>(), 25.0) << report["stops"].dump(2);
  EXPECT_EQ(report["datagrams"]["rejected"].size(), 0u) << report["datagrams"].dump();
}

TEST_F(EdgeSystem, SilentOperatorStopsTheRobotWhichKeepsBalancing) {
  op->hold(0.3F, 0.2F);
  ASSERT_TRUE(op->run_until([&] { return speed() > 0.2; }, 5s)) << sys.logs();
  op->go_silent();  // as if the operator's console had been killed: no stop is ever sent
  // The adaptive window for a 50 Hz source is a few periods (well under 250 ms): the ramp starts, and
  // the set-point reaches zero within half a second.
  ASSERT_TRUE(op->run_until([&] { return setpoint() == 0.0; }, 2s));
  op->run_for(3s);  // keeps balancing in place
  EXPECT_LT(std::abs(speed()), 0.05);
  EXPECT_FALSE(op->telemetry()->fell);
  const auto report = sys.stop_edge();
  ASSERT_TRUE(report["stops"].contains("window")) << report.dump(2);
  // The window expired no later than the paper's fixed 250 ms window (plus two 5 ms ticks): after
  // under a second of driving the adaptive window still rests on its pessimistic prior, which without
  // a loss burst seen never takes it past 250 ms. How much sooner it detects the loss once it has
  // learnt the link is measured by bench/edgecore_stop_latency.
  EXPECT_LE(report["stops"]["window"]["to_ramp_ms"]["max"].get<double>(), 260.0) << report.dump(2);
  EXPECT_FALSE(report["fell"].get<bool>());
}

TEST_F(EdgeSystem, EstopLatchesUntilReleaseAndAFreshDeadmanCommand) {
  op->hold(0.3F, 0.0F);
  ASSERT_TRUE(op->run_until([&] { return speed() > 0.2; }, 5s)) << sys.logs();
  op->estop();
  ASSERT_TRUE(op->run_until([&] { return op->telemetry()->estopped && setpoint() == 0.0; }, 2s));
  // Drive commands while latched move nothing.
  op->hold(0.3F, 0.0F);
  op->run_for(1s);
  EXPECT_EQ(setpoint(), 0.0);
  EXPECT_EQ(op->telemetry()->liveness_state, kEstopped);
  op->go_silent();
  op->estop_release();
  op->run_for(500ms);
  EXPECT_EQ(setpoint(), 0.0);  // a release alone does not move the robot
  op->hold(0.3F, 0.0F);        // a fresh deadman command does
  ASSERT_TRUE(op->run_until([&] { return setpoint() > 0.1; }, 3s));
  op->explicit_stop();
  op->run_for(1s);
  EXPECT_FALSE(op->telemetry()->fell);
}

TEST_F(EdgeSystem, ServerKilledWhileDrivingThenRestarted) {
  op->hold(0.3F, 0.0F);
  ASSERT_TRUE(op->run_until([&] { return speed() > 0.2; }, 5s)) << sys.logs();
  sys.server->send_signal(SIGKILL);
  sys.server->wait_for(2000ms);
  op->run_for(2500ms);  // the operator keeps "holding" into the void
  sys.start_server();   // same port
  op->go_silent();
  op->reregister();
  const auto before = op->telemetry_count();  // only telemetry relayed by the new server counts
  ASSERT_TRUE(op->run_until([&] { return op->accepted() && op->telemetry_count() > before + 5; }, 5s)) << sys.logs();
  op->run_for(500ms);
  // The edge ramped down when the relay died and stays stopped: link loss or window expiry, never motion.
  EXPECT_EQ(setpoint(), 0.0);
  EXPECT_LT(std::abs(speed()), 0.05);
  EXPECT_FALSE(op->telemetry()->fell);
  const auto report = sys.stop_edge();
  EXPECT_FALSE(report["fell"].get<bool>());
  EXPECT_TRUE(report["stops"].contains("window") || report["stops"].contains("link_lost")) << report.dump(2);
}

TEST_F(EdgeSystem, GarbageAndWrongKeysAreCountedNotObeyed) {
  // A sender with a wrong key and a burst of garbage at the server's port.
  protocol::KeyFile forged = sys.keys.op;
  forged.key = protocol::generate_key();
  TestOperator intruder(forged, sys.server_addr, 100);
  intruder.hold(0.5F, 0.0F);
  intruder.run_for(1s);
  transport::asio::io_context io;
  transport::udp::socket s(io, transport::udp::endpoint(transport::asio::ip::make_address("127.0.0.1"), 0));
  std::vector<std::uint8_t> junk(300);
  for (int i = 0; i < 1000; ++i) {
    for (auto& b : junk) b = static_cast<std::uint8_t>(i * 31 + (&b - junk.data()));
    s.send_to(transport::asio::buffer(junk.data(), static_cast<std::size_t>(i % 300) + 1),
              transport::parse_endpoint(sys.server_addr));
  }
  op->run_for(1s);
  EXPECT_EQ(setpoint(), 0.0);  // nothing moved the robot
  const auto server = sys.stop_server();
  ASSERT_TRUE(server.is_object()) << sys.logs();
  const auto rejected = server["datagrams"]["rejected"];
  EXPECT_GT(rejected.value("bad_tag", 0), 10) << rejected.dump();
  // Every junk datagram is counted: rejected by the receiver, or dropped before it by the ingress
  // policer (one source of 1000 at once is over a stranger's burst of 50; docs/fleet.md "Rate policing").
  std::uint64_t total = server["datagrams"]["policed"].get<std::uint64_t>();
  EXPECT_GT(total, 0u) << server["policer"].dump();
  for (auto& [k, v] : rejected.items()) total += v.get<std::uint64_t>();
  EXPECT_GE(total, 1000u) << rejected.dump() << server["policer"].dump();
}

}  // namespace
}  // namespace fogbot::systest
