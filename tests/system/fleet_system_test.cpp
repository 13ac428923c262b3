// The fleet through the real programs (docs/fleet.md): three NATS servers as one JetStream cluster,
// three fogbot-server relay nodes on it, the edge with the node list and an operator on node 3. The
// robot attaches to node 1 first. Relay node i is connected first to NATS server i - 1.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>

#include "sim/network/udp_proxy.hpp"
#include "tests/system/fleet_support.hpp"

namespace fogbot::systest {
namespace {

double mono_s(std::int64_t t_us) { return static_cast<double>(t_us) * 1e-6; }

class FleetSystem : public ::testing::Test {
 protected:
  void SetUp() override {
    fleet = std::make_unique<Fleet>(::testing::UnitTest::GetInstance()->current_test_info()->name());
    ASSERT_NO_THROW(fleet->start_cluster());
    for (std::size_t i = 0; i < Fleet::kNodes; ++i) fleet->start_node(i);
  }
  void start_edge(const std::string& node_1_address) {
    const std::string servers = node_1_address + "," + fleet->node_address(1);
    edge = std::make_unique<scenario::ChildProcess>(scenario::SpawnSpec{
        "edge", bin("fogbot-edge"),
        {"--server", servers, "--server-id", "1,2", "--key", fleet->keys.path("keys/robot.key"), "--scene", "empty",
         "--report", fleet->keys.path("edge.json")},
        fleet->keys.path("edge.log")});
  }
  /// The operator on node 3; waits until the robot's telemetry reaches it through the cluster.
  void start_operator() {
    op = std::make_unique<TestOperator>(fleet->keys.op, fleet->node_address(2), 100, 3);
    ASSERT_TRUE(op->run_until([&] { return op->synced() && op->telemetry_count() > 5; }, 15s)) << fleet->logs();
  }
  nlohmann::json stop_edge() {
    edge->terminate(5000ms);
    return read_json(fleet->keys.path("edge.json"));
  }
  double speed() const { return op->telemetry() ? op->telemetry()->linear_mps : NAN; }
  static nlohmann::json attachment_to(const nlohmann::json& report, int node) {
    for (const auto& a : report["relay"]["attachments"]) {
      if (a["node"] == node && a != report["relay"]["attachments"][0]) return a;
    }
    return nlohmann::json();
  }

  std::unique_ptr<Fleet> fleet;
  std::unique_ptr<scenario::ChildProcess> edge;
  std::unique_ptr<TestOperator> op;
};

TEST_F(FleetSystem, KillOfTheRobotsNodeWhileDrivingGivesControlBackWithinTwoSeconds) {
  start_edge(fleet->node_address(0));
  start_operator();
  op->hold(0.3F, 0.0F);
  ASSERT_TRUE(op->run_until([&] { return speed() > 0.2; }, 5s)) << fleet->logs();
  const std::int64_t kill_us = transport::now_us();
  fleet->nodes[0]->send_signal(SIGKILL);
  // The robot stops by its own liveness, attaches to node 2, and node 3 keeps publishing the
  // operator's drives for it: it moves again, and node 3 tells its operator the relay moved.
  const auto moved_events = [&] {
    return std::count_if(op->events().begin(), op->events().end(),
                         [](const protocol::Event& e) { return e.code == protocol::EventCode::relay_moved; });
  };
  op->run_for(1500ms);
  ASSERT_TRUE(op->run_until([&] { return speed() > 0.2; }, 6s)) << fleet->logs();
  EXPECT_GE(moved_events(), 1);
  op->explicit_stop();
  op->run_for(500ms);
  const auto report = stop_edge();
  ASSERT_TRUE(report.is_object()) << fleet->logs();
  const auto moved = attachment_to(report, 2);
  ASSERT_TRUE(moved.is_object() && moved["first_drive_mono_s"].is_number()) << report["relay"].dump(2);
  const double control_back_s = moved["first_drive_mono_s"].get<double>() - mono_s(kill_us);
  std::cout << "control back " << control_back_s << " s after the kill\n";
  EXPECT_LT(control_back_s, 2.0);
  EXPECT_LT(report["relay"]["nodes"][0]["last_command_mono_s"].get<double>(), moved["started_mono_s"].get<double>());
  EXPECT_FALSE(report["fell"].get<bool>());
}

TEST_F(FleetSystem, AfterAPartitionNothingOfTheOldNodeIsObeyed) {
  // The robot's hop to node 1 runs through the netsim proxy; node 1 stays alive.
  transport::asio::io_context proxy_io;
  netsim::ProxyConfig proxy_config;
  proxy_config.listen = transport::parse_endpoint("127.0.0.1:0");
  proxy_config.upstream = transport::parse_endpoint(fleet->node_address(0));
  netsim::UdpProxy proxy(proxy_io, proxy_config);
  auto work = transport::asio::make_work_guard(proxy_io);
  std::thread proxy_thread([&] { proxy_io.run(); });
  start_edge(transport::to_string(proxy.listen_endpoint()));
  start_operator();
  op->hold(0.3F, 0.0F);
  ASSERT_TRUE(op->run_until([&] { return speed() > 0.2; }, 5s)) << fleet->logs();
  proxy.set_paused(netsim::Direction::forward, true);
  proxy.set_paused(netsim::Direction::back, true);
  op->run_for(2000ms);  // the edge moves to node 2 after its 1 s link time-out
  // The hop comes back: whatever node 1 still sends (before it learns of the move) is not obeyed.
  proxy.set_paused(netsim::Direction::forward, false);
  proxy.set_paused(netsim::Direction::back, false);
  op->run_for(2000ms);
  ASSERT_TRUE(op->run_until([&] { return speed() > 0.2; }, 3s)) << fleet->logs();
  op->explicit_stop();
  op->run_for(500ms);
  const auto report = stop_edge();
  work.reset();
  proxy.stop();
  proxy_io.stop();
  proxy_thread.join();
  ASSERT_TRUE(report.is_object()) << fleet->logs();
  const auto moved = attachment_to(report, 2);
  ASSERT_TRUE(moved.is_object()) << report["relay"].dump(2);
  EXPECT_LT(report["relay"]["nodes"][0]["last_command_mono_s"].get<double>(), moved["started_mono_s"].get<double>())
      << report["relay"].dump(2);
  EXPECT_FALSE(report["fell"].get<bool>());
}

TEST_F(FleetSystem, LosingANatsServerDoesNotStopADrivingRobot) {
  start_edge(fleet->node_address(0));
  start_operator();
  op->hold(0.3F, 0.0F);
  ASSERT_TRUE(op->run_until([&] { return speed() > 0.2; }, 5s)) << fleet->logs();
  op->run_for(1000ms);
  // kill -9 of the NATS server the robot's node (1) is connected to, while the operator's drives
  // cross the cluster from node 3 to node 1: node 1 reconnects to another within milliseconds.
  fleet->nats->kill(0);
  double slowest = 1.0;
  for (const auto end = std::chrono::steady_clock::now() + 6s; std::chrono::steady_clock::now() < end;) {
    op->run_for(20ms);
    slowest = std::min(slowest, speed());
  }
  op->explicit_stop();
  op->run_for(500ms);
  const auto report = stop_edge();
  ASSERT_TRUE(report.is_object()) << fleet->logs();
  // Never stopped while the operator held the drive: no window expiry, no link loss, no move, and the
  // speed stayed near 0.3 m/s (a stop ramps it to 0 within half a second).
  EXPECT_EQ(report["window_expiries"], 0) << report["stops"].dump();
  EXPECT_FALSE(report["stops"].contains("link_lost")) << report["stops"].dump();
  EXPECT_EQ(report["relay"]["moves"], 0);
  EXPECT_GT(slowest, 0.2);
  EXPECT_FALSE(report["fell"].get<bool>());
}

}  // namespace
}  // namespace fogbot::systest
