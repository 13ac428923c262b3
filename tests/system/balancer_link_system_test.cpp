// The external balancer backend: fogbot-sim --serve as a separate low-level controller process,
// fogbot-edge --balancer udp in front of it, fogbot-server, and an in-test operator.
#include <gtest/gtest.h>
#include <signal.h>

#include <cmath>

#include "tests/system/system_support.hpp"

namespace fogbot::systest {
namespace {

TEST(BalancerLinkSystem, DrivesStopsAndSurvivesTheEdgeDying) {
  System sys("balancer-link");
  const protocol::KeyFile link{300, protocol::PeerRole::low_level, protocol::generate_key()};
  protocol::write_key_file(sys.keys.path("link.key"), link, true);
  const std::string lowlevel = "127.0.0.1:" + std::to_string(free_port());
  scenario::ChildProcess sim({"sim", bin("fogbot-sim"),
                              {"--serve", lowlevel, "--key", sys.keys.path("link.key"), "--serve-scene", "empty",
                               "--report", sys.keys.path("sim.json")},
                              sys.keys.path("sim.log")});
  sys.start_server();
  sys.start_edge("empty", {"--balancer", "udp", "--lowlevel", lowlevel, "--lowlevel-key", sys.keys.path("link.key")});
  TestOperator op(sys.keys.op, sys.server_addr, 100);
  ASSERT_TRUE(op.run_until([&] { return op.accepted() && op.synced() && op.telemetry_count() > 5; }, 10s)) << sys.logs();
  op.hold(0.3F, 0.0F);
  // The robot's speed comes back over the link as balancer_state and up to the operator as telemetry.
  ASSERT_TRUE(op.run_until([&] { return op.telemetry()->linear_mps > 0.2F; }, 5s)) << sys.logs();
  op.explicit_stop();
  ASSERT_TRUE(op.run_until([&] { return std::abs(op.telemetry()->linear_mps) < 0.05F; }, 3s));
  op.hold(0.3F, 0.0F);
  ASSERT_TRUE(op.run_until([&] { return op.telemetry()->linear_mps > 0.2F; }, 5s));
  // kill -9 the edge while driving: the low-level controller must bring the robot to rest by itself,
  // balancing, since no command will ever come again.
  sys.edge->send_signal(SIGKILL);
  sys.edge->wait_for(2000ms);
  op.run_for(3s);
  sim.terminate(5000ms);
  const auto report = read_json(sys.keys.path("sim.json"));
  ASSERT_TRUE(report.is_object()) << sys.logs();
  EXPECT_FALSE(report["fell"].get<bool>()) << report.dump(2);
  EXPECT_GE(report["command_timeouts"].get<int>(), 1) << report.dump(2);
  EXPECT_GT(report["commands"].get<int>(), 200) << report.dump(2);
  EXPECT_EQ(report["datagrams"]["rejected"].get<int>(), 0) << report.dump(2);
}

}  // namespace
}  // namespace fogbot::systest
