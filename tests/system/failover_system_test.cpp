// The edge's list of relay nodes through the real programs (docs/fleet.md): plain fogbot-servers
// with their own ids stand in for the fleet's nodes (a plain server relays an operator's commands to
// the robot once the robot has attached to it), a test-owned endpoint plays a node that sends what a
// node must not, and the netsim proxy cuts the robot's hop to its node. What is checked is the edge's
// side: control back through the next node within 2 s of a kill -9, nothing of a node the edge is not
// attached to ever obeyed, and nothing of the old node obeyed after the move.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>
#include <thread>

#include "sim/network/udp_proxy.hpp"
#include "tests/system/system_support.hpp"

namespace fogbot::systest {
namespace {

std::string address(unsigned short port) { return "127.0.0.1:" + std::to_string(port); }
double mono_s(std::int64_t t_us) { return static_cast<double>(t_us) * 1e-6; }

/// Runs every operator in turn, a few milliseconds each, for `d` (each sends its drives at 50 Hz).
void run_all(const std::vector<TestOperator*>& ops, std::chrono::milliseconds d) {
  const auto end = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < end) {
    for (TestOperator* op : ops) op->run_for(4ms);
  }
}
bool run_all_until(const std::vector<TestOperator*>& ops, const std::function<bool()>& pred,
                   std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    run_all(ops, 10ms);
  }
  return pred();
}

class FailoverSystem : public ::testing::Test {
 protected:
  KeyDir keys{::testing::UnitTest::GetInstance()->current_test_info()->name()};
  std::map<std::string, std::unique_ptr<scenario::ChildProcess>> processes;

  void start_node(const std::string& name, std::uint32_t id, unsigned short port) {
    processes[name] = std::make_unique<scenario::ChildProcess>(scenario::SpawnSpec{
        name, bin("fogbot-server"),
        {"--listen", address(port), "--server-id", std::to_string(id), "--keys", keys.path("keys"), "--report",
         keys.path(name + ".json"), "--no-view"},
        keys.path(name + ".log")});
  }
  void start_edge(const std::string& servers, const std::string& ids, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{"--server", servers, "--server-id", ids, "--key", keys.path("keys/robot.key"),
                                  "--scene", "empty", "--report", keys.path("edge.json")};
    args.insert(args.end(), extra.begin(), extra.end());
    processes["edge"] =
        std::make_unique<scenario::ChildProcess>(scenario::SpawnSpec{"edge", bin("fogbot-edge"), args, keys.path("edge.log")});
  }
  nlohmann::json stop_edge() {
    processes["edge"]->terminate(5000ms);
    return read_json(keys.path("edge.json"));
  }
  std::string logs() const {
    std::string out;
    for (const auto& [name, process] : processes) {
      std::ifstream in(keys.path(name + ".log"));
      out += "--- " + name + "\n" + std::string(std::istreambuf_iterator<char>(in), {});
    }
    return out;
  }
  static double speed(const TestOperator& op) { return op.telemetry() ? op.telemetry()->linear_mps : NAN; }
};

// The relay record of an edge report: node `index` of the list, and the attachment to node `id`
// after the first (the one the move made).
const nlohmann::json& node_of(const nlohmann::json& report, std::size_t index) {
  return report["relay"]["nodes"][index];
}
nlohmann::json attachment_to(const nlohmann::json& report, std::uint32_t id) {
  const auto& list = report["relay"]["attachments"];
  for (std::size_t i = 1; i < list.size(); ++i) {
    if (list[i]["node"] == id) return list[i];
  }
  return nlohmann::json();
}

TEST_F(FailoverSystem, KillOfTheRobotsNodeGivesControlBackThroughTheNextWithinTwoSeconds) {
  const unsigned short port_a = free_port(), port_b = free_port();
  start_node("node-a", 1, port_a);
  start_node("node-b", 2, port_b);
  start_edge(address(port_a) + "," + address(port_b), "1,2");
  TestOperator op_a(keys.op, address(port_a), 100, 1), op_b(keys.op, address(port_b), 100, 2);
  const std::vector<TestOperator*> ops{&op_a, &op_b};
  ASSERT_TRUE(run_all_until(ops, [&] { return op_a.synced() && op_b.synced() && op_a.telemetry_count() > 5; }, 10s))
      << logs();
  op_a.hold(0.3F, 0.0F);
  op_b.hold(0.3F, 0.0F);  // node B drops these (no robot) until the robot attaches to it
  ASSERT_TRUE(run_all_until(ops, [&] { return speed(op_a) > 0.2; }, 5s)) << logs();
  EXPECT_EQ(op_b.telemetry_count(), 0u);  // node B has not seen the robot

  const std::int64_t kill_us = transport::now_us();
  processes["node-a"]->send_signal(SIGKILL);
  // The teleop window stops the robot, the link time-out (1 s) moves the edge to node B, and node B
  // relays operator B's drives: the robot moves again.
  ASSERT_TRUE(run_all_until(ops, [&] { return op_b.telemetry_count() > 0 && speed(op_b) > 0.2; }, 6s)) << logs();
  op_b.explicit_stop();
  run_all(ops, 500ms);
  const auto report = stop_edge();
  ASSERT_TRUE(report.is_object()) << logs();
  EXPECT_FALSE(report["fell"].get<bool>());
  EXPECT_EQ(report["relay"]["moves"], 1) << report["relay"].dump(2);
  EXPECT_EQ(report["relay"]["attached"], 2);
  const auto moved = attachment_to(report, 2);
  ASSERT_TRUE(moved.is_object()) << report["relay"].dump(2);
  EXPECT_EQ(moved["epoch"].get<std::uint64_t>(), report["relay"]["attachments"][0]["epoch"].get<std::uint64_t>() + 1);
  // Control back: the first drive obeyed through node B, within 2 s of the kill (the 1 s link
  // time-out, a hello and a ping on loopback, the next 50 Hz drive).
  ASSERT_TRUE(moved["first_drive_mono_s"].is_number()) << report["relay"].dump(2);
  const double control_back_s = moved["first_drive_mono_s"].get<double>() - mono_s(kill_us);
  std::cout << "control back " << control_back_s << " s after the kill\n";
  // Not before the link time-out, counted from node A's last datagram (a drive, at most 20 ms before
  // the kill; 0.3 s leaves room for a loaded machine): the edge did not move early.
  EXPECT_GT(control_back_s, 0.7);
  EXPECT_LT(control_back_s, 2.0);
  // The robot stopped by its own liveness before the move, and node A's last command is older.
  EXPECT_TRUE(report["stops"].contains("window") || report["stops"].contains("link_lost")) << report["stops"].dump();
  EXPECT_LT(node_of(report, 0)["last_command_mono_s"].get<double>(), moved["started_mono_s"].get<double>());
  EXPECT_GT(node_of(report, 1)["commands"].get<int>(), 10);
}

/// A relay node played by the test: an endpoint with node id 2 that answers hellos and pings like a
/// node, and sends drives at `linear_mps` (50 Hz) to the edge while `driving`.
class FakeNode {
 public:
  FakeNode(const protocol::KeyFile& robot_key, std::uint32_t id, const transport::udp::endpoint& edge)
      : key_(robot_key), edge_(edge) {
    keys_.add(robot_key.id, protocol::PeerRole::robot, robot_key.key);
    endpoint_ = std::make_unique<transport::Endpoint>(io_, transport::parse_endpoint("127.0.0.1:0"), keys_, id,
                                                      [this](const protocol::Packet& p, const transport::udp::endpoint&) {
                                                        on_packet(p);
                                                      });
  }
  void run_for(std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      const std::int64_t t = transport::now_us();
      if (driving && t >= next_drive_us_) {
        next_drive_us_ = t + 20'000;
        endpoint_->send(edge_, key_.key,
                        protocol::Drive{protocol::CommandSource::teleop, true, 300, linear_mps, 0.0F, 0.0F, ++seq_, t});
        // An e-stop now and then, which would latch if it were obeyed before the edge attaches here.
        if (!answer_hellos && seq_ % 10 == 0) endpoint_->send(edge_, key_.key, protocol::EStop{0, t});
      }
      io_.run_for(2ms);
      io_.restart();
    }
  }
  [[nodiscard]] std::string address() const { return transport::to_string(endpoint_->local_endpoint()); }
  bool driving = false;
  float linear_mps = 0;
  bool answer_hellos = false;

 private:
  void on_packet(const protocol::Packet& p) {
    const std::int64_t t = transport::now_us();
    if (std::holds_alternative<protocol::Hello>(p.message) && answer_hellos) {
      endpoint_->send(edge_, key_.key, protocol::HelloAck{protocol::HelloResult::accepted, 0, 3000});
    }
    if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) {
      endpoint_->send(edge_, key_.key, protocol::Pong{ping->ping_id, p.header.send_time_us, t});
    }
  }
  transport::asio::io_context io_;
  protocol::KeyFile key_;
  transport::udp::endpoint edge_;
  protocol::Keyring keys_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  std::uint64_t seq_ = 1'000'000;
  std::int64_t next_drive_us_ = 0;
};

TEST_F(FailoverSystem, ANodeTheEdgeIsNotAttachedToIsNeverObeyed) {
  const unsigned short port_a = free_port(), edge_port = free_port();
  const auto edge_address = transport::parse_endpoint(address(edge_port));
  start_node("node-a", 1, port_a);
  FakeNode node_b(keys.robot, 2, edge_address);
  start_edge(address(port_a) + "," + node_b.address(), "1,2", {"--bind", address(edge_port)});
  TestOperator op_a(keys.op, address(port_a), 100, 1);
  ASSERT_TRUE(op_a.run_until([&] { return op_a.synced() && op_a.telemetry_count() > 5; }, 10s)) << logs();
  op_a.hold(0.2F, 0.0F);
  node_b.driving = true;
  node_b.linear_mps = 0.6F;
  double max_setpoint = 0;
  bool estopped = false;
  const auto watch = [&] {
    if (!op_a.telemetry()) return;
    max_setpoint = std::max<double>(max_setpoint, op_a.telemetry()->setpoint_linear_mps);
    estopped = estopped || op_a.telemetry()->estopped;
  };
  for (const auto end = std::chrono::steady_clock::now() + 3s; std::chrono::steady_clock::now() < end;) {
    op_a.run_for(4ms);
    node_b.run_for(2ms);
    watch();
  }
  // Only operator A's 0.2 m/s through node A moved the robot; no 0.6 m/s drive and no e-stop of
  // node B acted.
  EXPECT_GT(max_setpoint, 0.15);
  EXPECT_LE(max_setpoint, 0.2 + 1e-6);
  EXPECT_FALSE(estopped);

  // Node A dies, and a spoofer holding the robot's key sends drives with node A's id from an address
  // that is not node A's (made now, so that its sequence is ahead of node A's and passes the replay
  // window): dropped as well.
  processes["node-a"]->send_signal(SIGKILL);
  FakeNode spoofer(keys.robot, 1, edge_address);
  spoofer.driving = true;
  spoofer.linear_mps = 0.6F;
  for (const auto end = std::chrono::steady_clock::now() + 600ms; std::chrono::steady_clock::now() < end;) {
    spoofer.run_for(4ms);
    node_b.run_for(2ms);
  }
  // Then node B answers: the same sender, obeyed once the edge has moved to it.
  spoofer.driving = false;
  node_b.answer_hellos = true;
  node_b.linear_mps = 0.3F;
  node_b.run_for(3500ms);
  const auto report = stop_edge();
  ASSERT_TRUE(report.is_object()) << logs();
  const auto& a = node_of(report, 0);
  const auto& b = node_of(report, 1);
  // Node B sent about 150 drives and 15 e-stops in the 3 s, the spoofer 30 drives and 3 e-stops.
  EXPECT_GT(b["dropped"]["other_node"].get<int>(), 100) << report["relay"].dump(2);
  EXPECT_GT(a["dropped"]["wrong_address"].get<int>(), 20) << report["relay"].dump(2);
  const auto moved = attachment_to(report, 2);
  ASSERT_TRUE(moved.is_object()) << report["relay"].dump(2);
  ASSERT_TRUE(moved["first_drive_mono_s"].is_number()) << report["relay"].dump(2);
  // Nothing of node B acted before the move; its drives did after it.
  EXPECT_GT(b["commands"].get<int>(), 0);
  EXPECT_GE(moved["first_drive_mono_s"].get<double>(), moved["started_mono_s"].get<double>());
  EXPECT_LT(a["last_command_mono_s"].get<double>(), moved["started_mono_s"].get<double>());
  EXPECT_FALSE(report["fell"].get<bool>());
}

TEST_F(FailoverSystem, AfterAPartitionNothingOfTheOldNodeIsObeyed) {
  const unsigned short port_a = free_port(), port_b = free_port();
  start_node("node-a", 1, port_a);
  start_node("node-b", 2, port_b);
  // The robot's hop to node A runs through the netsim proxy, which the test cuts (both directions).
  transport::asio::io_context proxy_io;
  netsim::ProxyConfig proxy_config;
  proxy_config.listen = transport::parse_endpoint("127.0.0.1:0");
  proxy_config.upstream = transport::parse_endpoint(address(port_a));
  netsim::UdpProxy proxy(proxy_io, proxy_config);
  auto work = transport::asio::make_work_guard(proxy_io);
  std::thread proxy_thread([&] { proxy_io.run(); });
  const std::string proxy_address = transport::to_string(proxy.listen_endpoint());
  start_edge(proxy_address + "," + address(port_b), "1,2");
  TestOperator op_a(keys.op, address(port_a), 100, 1), op_b(keys.op, address(port_b), 100, 2);
  const std::vector<TestOperator*> ops{&op_a, &op_b};
  ASSERT_TRUE(run_all_until(ops, [&] { return op_a.synced() && op_b.synced() && op_a.telemetry_count() > 5; }, 10s))
      << logs();
  op_a.hold(0.3F, 0.0F);
  op_b.hold(0.15F, 0.0F);
  ASSERT_TRUE(run_all_until(ops, [&] { return speed(op_a) > 0.2; }, 5s)) << logs();

  // Node A stays alive and keeps relaying operator A's drives; the robot's hop to it is cut. The edge
  // moves to node B after its link time-out. The hop comes back 1.8 s after the cut, while node A
  // still holds the robot's session (3 s): node A's drives reach the edge again, and are dropped.
  proxy.set_paused(netsim::Direction::forward, true);
  proxy.set_paused(netsim::Direction::back, true);
  run_all(ops, 1800ms);
  proxy.set_paused(netsim::Direction::forward, false);
  proxy.set_paused(netsim::Direction::back, false);
  ASSERT_TRUE(run_all_until(ops, [&] { return op_b.telemetry_count() > 0; }, 3s)) << logs();
  run_all(ops, 2500ms);
  // Operator B's 0.15 m/s drives the robot, not operator A's 0.3 m/s.
  EXPECT_NEAR(speed(op_b), 0.15, 0.05);
  const auto report = stop_edge();
  work.reset();
  proxy.stop();
  proxy_io.stop();
  proxy_thread.join();
  ASSERT_TRUE(report.is_object()) << logs();
  const auto moved = attachment_to(report, 2);
  ASSERT_TRUE(moved.is_object()) << report["relay"].dump(2);
  const auto& a = node_of(report, 0);
  // Node A's datagrams reached the edge after the move (between the restore and the expiry of its
  // session of the robot) and every one was dropped: its last command that acted came before it.
  EXPECT_GT(a["dropped"]["other_node"].get<int>(), 10) << report["relay"].dump(2);
  EXPECT_LT(a["last_command_mono_s"].get<double>(), moved["started_mono_s"].get<double>());
  ASSERT_TRUE(moved["first_drive_mono_s"].is_number()) << report["relay"].dump(2);
  EXPECT_FALSE(report["fell"].get<bool>());
}

}  // namespace
}  // namespace fogbot::systest
