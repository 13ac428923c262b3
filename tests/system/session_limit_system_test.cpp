// A relay node at its session limit (docs/fleet.md, "Scale"), through the real fogbot-server with a
// small --max-sessions: the real fogbot-edge and an emulated robot (sim::EmulatedRobot) beyond the
// limit are refused with `full`, counted by reason in the server's report and logged clearly by the
// edge, while the sessions already up (an operator driving a real fogbot-edge, an emulated robot)
// keep their traffic.
#include <gtest/gtest.h>

#include <fstream>

#include "sim/emulator/emulated_robot.hpp"
#include "tests/system/system_support.hpp"

namespace fogbot::systest {
namespace {

/// An emulated robot on its own socket and io_context, pumped by the test.
class EmulatedPeer {
 public:
  EmulatedPeer(const protocol::KeyFile& key, const std::string& server) : key_(key), server_(transport::parse_endpoint(server)) {
    ring_.add(1, protocol::PeerRole::server, key.key);
    sim::EmulatedRobotConfig config;
    config.robot_id = key.id;
    config.hello_retry_us = 200'000;
    robot_ = std::make_unique<sim::EmulatedRobot>(config, transport::now_us());
    endpoint_ = std::make_unique<transport::Endpoint>(
        io_, transport::parse_endpoint("127.0.0.1:0"), ring_, key.id, [this](const protocol::Packet& p, const transport::udp::endpoint&) {
          if (auto answer = robot_->on_message(p.message, p.header.send_time_us, transport::now_us())) {
            endpoint_->send(server_, key_.key, *answer);
          }
          ++received_;
        });
  }
  void pump() {
    if (auto m = robot_->tick(transport::now_us())) endpoint_->send(server_, key_.key, *m);
    io_.poll();
    io_.restart();
  }
  [[nodiscard]] const sim::EmulatedRobot& robot() const { return *robot_; }
  [[nodiscard]] std::uint64_t received() const { return received_; }

 private:
  transport::asio::io_context io_;
  protocol::KeyFile key_;
  transport::udp::endpoint server_;
  protocol::Keyring ring_;
  std::unique_ptr<sim::EmulatedRobot> robot_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  std::uint64_t received_ = 0;
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(SessionLimit, ANodeAtItsLimitRefusesNewRobotsAsFullAndKeepsTheSessionsItHas) {
  System sys("session-limit");
  const protocol::KeyFile emulated{101, protocol::PeerRole::robot, protocol::generate_key()};
  const protocol::KeyFile late_emulated{102, protocol::PeerRole::robot, protocol::generate_key()};
  const protocol::KeyFile late_edge{103, protocol::PeerRole::robot, protocol::generate_key()};
  for (const auto* k : {&emulated, &late_emulated, &late_edge}) {
    protocol::write_key_file(sys.keys.dir / "keys" / ("robot-" + std::to_string(k->id) + ".key"), *k, true);
  }
  // Three sessions: the edge's robot 100, operator 200 driving it, emulated robot 101.
  sys.start_server({"--max-sessions", "3"});
  sys.start_edge("empty");
  TestOperator op(sys.keys.op, sys.server_addr, 100);
  ASSERT_TRUE(op.run_until([&] { return op.accepted() && op.synced() && op.telemetry_count() > 5; }, 10s)) << sys.logs();
  op.hold(0.3F, 0.0F);
  EmulatedPeer first(emulated, sys.server_addr);
  const auto pump_for = [&](std::chrono::milliseconds d, const std::function<bool()>& until) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end && !until()) {
      op.run_for(5ms);
      first.pump();
    }
  };
  pump_for(5s, [&] { return first.robot().state() == sim::EmulatedRobotState::accepted; });
  ASSERT_EQ(first.robot().state(), sim::EmulatedRobotState::accepted) << sys.logs();

  // Beyond the limit: an emulated robot and a real fogbot-edge.
  EmulatedPeer late(late_emulated, sys.server_addr);
  auto edge = std::make_unique<scenario::ChildProcess>(scenario::SpawnSpec{
      "late-edge", bin("fogbot-edge"),
      {"--server", sys.server_addr, "--key", (sys.keys.dir / "keys/robot-103.key").string(), "--scene", "empty"},
      sys.keys.path("late-edge.log")});
  const std::uint64_t telemetry_before = op.telemetry_count();
  const std::uint64_t first_received_before = first.received();
  const auto end = std::chrono::steady_clock::now() + 4s;
  while (std::chrono::steady_clock::now() < end) {
    op.run_for(5ms);
    first.pump();
    late.pump();
  }
  EXPECT_EQ(late.robot().state(), sim::EmulatedRobotState::refused);
  ASSERT_TRUE(late.robot().last_refusal());
  EXPECT_EQ(*late.robot().last_refusal(), protocol::HelloResult::full);
  EXPECT_GE(late.robot().counters().hello_results[static_cast<std::size_t>(protocol::HelloResult::full)], 10U);  // 4 s / 200 ms

  // The sessions already up kept their traffic: the driven edge's telemetry at 20 Hz (80 in 4 s;
  // at least half on a loaded machine), moving at the held speed; the first emulated robot still
  // answered (the node's pings and acks at least).
  EXPECT_GT(op.telemetry_count() - telemetry_before, 40U);
  ASSERT_TRUE(op.telemetry());
  EXPECT_GT(op.telemetry()->linear_mps, 0.2F) << sys.logs();
  EXPECT_GT(first.received(), first_received_before);
  EXPECT_EQ(first.robot().state(), sim::EmulatedRobotState::accepted);

  edge->terminate(5000ms);
  const std::string edge_log = read_text(sys.keys.path("late-edge.log"));
  EXPECT_NE(edge_log.find("refused by relay node 1"), std::string::npos) << edge_log;
  EXPECT_NE(edge_log.find("full, the node is at its session limit (fogbot-server --max-sessions)"), std::string::npos)
      << edge_log;
  // Logged once for this node and attachment, not at every hello (about 8 in 4 s).
  std::size_t lines = 0;
  for (std::size_t at = edge_log.find("refused by"); at != std::string::npos; at = edge_log.find("refused by", at + 1)) ++lines;
  EXPECT_EQ(lines, 1U) << edge_log;

  const auto report = sys.stop_server();
  ASSERT_TRUE(report.is_object()) << sys.logs();
  EXPECT_EQ(report["sessions"]["open"], 3) << report["sessions"].dump();
  EXPECT_GE(report["sessions"]["refused_by_reason"]["full"].get<std::uint64_t>(), 12U) << report["sessions"].dump();
  EXPECT_EQ(report["sessions"]["refused_by_reason"]["not_allowed"], 0);
  EXPECT_EQ(report["sessions"]["refused"], report["sessions"]["refused_by_reason"]["full"]);
}

}  // namespace
}  // namespace fogbot::systest
