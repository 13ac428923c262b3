// The ingress policer through ServerNode on loopback (the node fogbot-server runs): a robot that
// floods its telemetry is cut to its rate before authentication and counted in the report, once in
// policed_sources; a well-behaved robot beside it keeps its session and its operator's drives; an
// operator that overruns its own bucket with drives still gets its stop to the robot.
#include <chrono>
#include <functional>
#include <memory>
#include <optional>

#include <gtest/gtest.h>

#include "server/server_node.hpp"
#include "tests/common/run_io_until.hpp"

namespace fogbot::server {
namespace {

using transport::udp;

constexpr std::uint32_t kRobot = 10, kFlooder = 11, kOperator = 100;

struct Peer {
  Peer(transport::asio::io_context& io, std::uint32_t peer_id, const protocol::Key& peer_key) : key(peer_key) {
    ring.add(1, protocol::PeerRole::server, key);
    endpoint = std::make_unique<transport::Endpoint>(
        io, transport::parse_endpoint("127.0.0.1:0"), ring, peer_id, [this](const protocol::Packet& p, const udp::endpoint& from) {
          if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) accepted = ack->result == protocol::HelloResult::accepted;
          if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) {
            endpoint->send(from, this->key, protocol::Pong{ping->ping_id, p.header.send_time_us, transport::now_us()});
          }
          if (std::holds_alternative<protocol::Drive>(p.message)) ++drives;
          if (const auto* stop = std::get_if<protocol::Stop>(&p.message)) last_stop = *stop;
        });
  }
  void send(const udp::endpoint& to, const protocol::Message& m) { endpoint->send(to, key, m); }

  protocol::Key key;
  protocol::Keyring ring;
  std::unique_ptr<transport::Endpoint> endpoint;
  bool accepted = false;
  int drives = 0;
  std::optional<protocol::Stop> last_stop;
};

bool run_until(transport::asio::io_context& io, const std::function<bool()>& done) {
  return fogbot::testing::run_io_until(io, done);
}

/// Sends `n` copies of what `make` gives, 50 at a time with the io_context run in between (so
/// that the node reads them as they come: the kernel's socket buffer may hold fewer than n).
void blast(transport::asio::io_context& io, Peer& from, const udp::endpoint& to, int n,
           const std::function<protocol::Message(int)>& make) {
  for (int i = 0; i < n; ++i) {
    from.send(to, make(i));
    if (i % 50 == 49) {
      io.poll();
      io.restart();
    }
  }
  io.poll();
  io.restart();
}

TEST(ServerNodePolicer, AFloodingRobotIsPolicedWhileAWellBehavedOneKeepsItsSessionAndAStopPasses) {
  transport::asio::io_context io;
  const protocol::Key robot_key = protocol::generate_key(), flooder_key = protocol::generate_key(),
                      operator_key = protocol::generate_key();
  protocol::Keyring keys;
  keys.add(kRobot, protocol::PeerRole::robot, robot_key);
  keys.add(kFlooder, protocol::PeerRole::robot, flooder_key);
  keys.add(kOperator, protocol::PeerRole::operator_console, operator_key);
  Peer robot{io, kRobot, robot_key}, flooder{io, kFlooder, flooder_key}, op{io, kOperator, operator_key};

  ServerConfig config;
  config.listen = transport::parse_endpoint("127.0.0.1:0");
  config.view = false;
  config.worker_priority = vision::ThreadPriority::normal;
  ServerNode node(io, config, keys, AccessList{});
  const udp::endpoint server = node.local_endpoint();
  robot.send(server, protocol::Hello{protocol::PeerRole::robot, 0, "robot"});
  flooder.send(server, protocol::Hello{protocol::PeerRole::robot, 0, "flooder"});
  op.send(server, protocol::Hello{protocol::PeerRole::operator_console, kRobot, "op"});
  ASSERT_TRUE(run_until(io, [&] {
    const RobotCloudState s = node.export_robot(kRobot);
    return robot.accepted && flooder.accepted && op.accepted && s.route.robot && s.route.robot->clock.valid() &&
           s.route.operators.size() == 1 && s.route.operators[0].session.clock.valid();
  }));

  // The flooder sends 5000 telemetry datagrams in a few tens of milliseconds (its rate: 200 a
  // second, a burst of 100), while the operator drives robot 10 at 50 Hz for 0.4 s.
  std::uint64_t seq = 1;
  auto drive = [&] {
    return protocol::Drive{protocol::CommandSource::teleop, true, 300, 0.2F, 0, 0, seq++, transport::now_us()};
  };
  for (int k = 0; k < 20; ++k) {
    blast(io, flooder, server, 250, [](int) {
      protocol::Telemetry t;
      t.robot_time_us = transport::now_us();
      return protocol::Message{t};
    });
    op.send(server, drive());
    io.run_for(std::chrono::milliseconds(20));
    io.restart();
  }
  ASSERT_TRUE(run_until(io, [&] { return robot.drives >= 20; }));
  nlohmann::json report = node.report();
  const nlohmann::json& policer = report["policer"];
  ASSERT_EQ(policer["enabled"], true);
  EXPECT_GT(policer["dropped_by_reason"]["control_rate"].get<std::uint64_t>(), 4'000U) << policer.dump();
  EXPECT_EQ(policer["policed_sources"], 1);  // the flooder only
  EXPECT_EQ(report["datagrams"]["policed"], policer["dropped"]);
  EXPECT_EQ(report["sessions"]["open"], 3);
  EXPECT_EQ(report["sessions"]["expired"], 0);
  EXPECT_EQ(robot.drives, 20);  // every drive of the well-behaved operator reached its robot

  // The operator now overruns its own bucket (3000 drives at once, burst 500) and sends a stop: the
  // stop passes, from its stop reserve, and reaches the robot.
  blast(io, op, server, 3'000, [&](int) { return protocol::Message{drive()}; });
  const std::uint64_t stop_seq = seq++;
  op.send(server, protocol::Stop{protocol::CommandSource::teleop, 0, stop_seq, transport::now_us()});
  ASSERT_TRUE(run_until(io, [&] { return robot.last_stop && robot.last_stop->origin_seq == stop_seq; }));
  report = node.report();
  EXPECT_EQ(report["policer"]["policed_sources"], 2);
  EXPECT_GT(report["policer"]["dropped_by_reason"]["control_rate"].get<std::uint64_t>(), 4'000U + 2'000U);
  EXPECT_EQ(report["policer"]["dropped_by_reason"]["stop_rate"], 0);
  EXPECT_EQ(report["sessions"]["open"], 3);
  node.shutdown();
}

TEST(ServerNodePolicer, OffLetsTheFloodThrough) {
  transport::asio::io_context io;
  const protocol::Key flooder_key = protocol::generate_key();
  protocol::Keyring keys;
  keys.add(kFlooder, protocol::PeerRole::robot, flooder_key);
  Peer flooder{io, kFlooder, flooder_key};
  ServerConfig config;
  config.listen = transport::parse_endpoint("127.0.0.1:0");
  config.view = false;
  config.worker_priority = vision::ThreadPriority::normal;
  config.policer = parse_policer_config("off");
  ServerNode node(io, config, keys, AccessList{});
  flooder.send(node.local_endpoint(), protocol::Hello{protocol::PeerRole::robot, 0, "flooder"});
  ASSERT_TRUE(run_until(io, [&] { return flooder.accepted; }));
  blast(io, flooder, node.local_endpoint(), 1'000, [](int) { return protocol::Message{protocol::Telemetry{}}; });
  const nlohmann::json report = node.report();
  EXPECT_EQ(report["policer"]["enabled"], false);
  EXPECT_EQ(report["datagrams"]["policed"], 0);
  // Every datagram was authenticated (the kernel may have dropped a few on a loaded machine).
  EXPECT_GT(report["datagrams"]["received"].get<std::uint64_t>(), 900U);
  node.shutdown();
}

}  // namespace
}  // namespace fogbot::server
