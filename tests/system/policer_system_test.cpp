// The ingress policer (docs/fleet.md, "Rate policing") through the real fogbot-server: a registered
// robot that floods its telemetry at about 20000 datagrams a second is policed (counted by reason in
// the server's report, logged once), while an operator drives the real fogbot-edge through the same
// server: its telemetry keeps coming at the held speed, and its explicit stop, sent during the
// flood, stops the robot.
#include <gtest/gtest.h>

#include <fstream>

#include "tests/system/system_support.hpp"

namespace fogbot::systest {
namespace {

/// A robot on its own socket that says hello, then floods telemetry when pumped.
class Flooder {
 public:
  Flooder(const protocol::KeyFile& key, const std::string& server) : key_(key), server_(transport::parse_endpoint(server)) {
    ring_.add(1, protocol::PeerRole::server, key.key);
    endpoint_ = std::make_unique<transport::Endpoint>(
        io_, transport::parse_endpoint("127.0.0.1:0"), ring_, key.id, [this](const protocol::Packet& p, const transport::udp::endpoint&) {
          if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) accepted_ = ack->result == protocol::HelloResult::accepted;
          if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) {
            endpoint_->send(server_, key_.key, protocol::Pong{ping->ping_id, p.header.send_time_us, transport::now_us()});
          }
        });
  }
  void hello() { endpoint_->send(server_, key_.key, protocol::Hello{protocol::PeerRole::robot, 0, "flooder"}); }
  void flood(int n) {
    for (int i = 0; i < n; ++i) {
      protocol::Telemetry t;
      t.robot_time_us = transport::now_us();
      endpoint_->send(server_, key_.key, t);
      ++sent_;
    }
    poll();
  }
  void poll() {
    io_.poll();
    io_.restart();
  }
  [[nodiscard]] bool accepted() const { return accepted_; }
  [[nodiscard]] std::uint64_t sent() const { return sent_; }

 private:
  transport::asio::io_context io_;
  protocol::KeyFile key_;
  transport::udp::endpoint server_;
  protocol::Keyring ring_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  bool accepted_ = false;
  std::uint64_t sent_ = 0;
};

TEST(Policer, AFloodingRobotIsPolicedWhileAnotherIsDrivenAndStopped) {
  System sys("policer");
  const protocol::KeyFile flooder_key{101, protocol::PeerRole::robot, protocol::generate_key()};
  protocol::write_key_file(sys.keys.dir / "keys" / "robot-101.key", flooder_key, true);
  sys.start_server();
  sys.start_edge("empty");
  TestOperator op(sys.keys.op, sys.server_addr, 100);
  ASSERT_TRUE(op.run_until([&] { return op.accepted() && op.synced() && op.telemetry_count() > 5; }, 10s)) << sys.logs();
  Flooder flooder(flooder_key, sys.server_addr);
  const auto hello_end = std::chrono::steady_clock::now() + 5s;
  while (!flooder.accepted() && std::chrono::steady_clock::now() < hello_end) {
    flooder.hello();
    op.run_for(50ms);
    flooder.poll();
  }
  ASSERT_TRUE(flooder.accepted()) << sys.logs();

  // Driven at 0.3 m/s; after 1.5 s the flood starts: 100 datagrams every 5 ms of the operator's loop.
  op.hold(0.3F, 0.0F);
  op.run_for(1500ms);
  const auto flood_for = [&](std::chrono::milliseconds d, const std::function<bool()>& until) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end && !until()) {
      flooder.flood(100);
      op.run_for(5ms);
    }
  };
  const std::uint64_t telemetry_before = op.telemetry_count();
  flood_for(3s, [] { return false; });
  // The driven edge's telemetry kept coming (20 Hz: 60 in 3 s; at least half on a loaded machine)
  // at the held speed.
  EXPECT_GT(op.telemetry_count() - telemetry_before, 30U) << sys.logs();
  ASSERT_TRUE(op.telemetry());
  EXPECT_GT(op.telemetry()->linear_mps, 0.2F) << sys.logs();

  // The operator's stop, during the flood, stops the robot.
  op.explicit_stop();
  flood_for(3s, [&] { return op.telemetry()->setpoint_linear_mps == 0.0F; });
  EXPECT_EQ(op.telemetry()->setpoint_linear_mps, 0.0F) << sys.logs();
  const std::uint64_t flooded = flooder.sent();

  const auto edge_report = sys.stop_edge();
  const auto report = sys.stop_server();
  ASSERT_TRUE(report.is_object()) << sys.logs();
  ASSERT_TRUE(report.contains("policer")) << report.dump(2);
  const auto& policer = report["policer"];
  EXPECT_EQ(policer["enabled"], true);
  // The flooder's rate is a robot's (200 a second, burst 100): over about 3.5 s at most ~900 of
  // its datagrams pass; the kernel may drop some of the rest before the node reads them.
  EXPECT_GT(flooded, 20'000U);
  EXPECT_GT(policer["dropped_by_reason"]["control_rate"].get<std::uint64_t>(), flooded / 2) << policer.dump(2);
  EXPECT_EQ(policer["dropped_by_reason"]["stop_rate"], 0);
  EXPECT_EQ(policer["policed_sources"], 1) << policer.dump(2);  // the flooder's only
  EXPECT_EQ(report["datagrams"]["policed"], policer["dropped"]);
  EXPECT_EQ(report["sessions"]["expired"], 0) << report["sessions"].dump();
  ASSERT_TRUE(edge_report.is_object()) << sys.logs();
  EXPECT_TRUE(edge_report["stops"].contains("explicit")) << edge_report["stops"].dump(2);
  // Logged once for the flooder, not per datagram.
  std::ifstream in(sys.keys.path("server.log"));
  const std::string log((std::istreambuf_iterator<char>(in)), {});
  std::size_t lines = 0;
  for (std::size_t at = log.find("policing "); at != std::string::npos; at = log.find("policing ", at + 1)) ++lines;
  EXPECT_EQ(lines, 1U) << log;
}

}  // namespace
}  // namespace fogbot::systest
