// Relay nodes in-process (ServerNode with a cluster configuration) on a real NATS cluster: a pickup
// in progress on node B is checkpointed at the controller's rate with the pickup checkpoint's codec
// (server/robot_checkpoint.hpp) and resumed by node C, where it was, when the robot moves there.
#include <unistd.h>

#include <cstdlib>

#include <gtest/gtest.h>

#include "scenario/nats_cluster.hpp"
#include "server/server_node.hpp"
#include "tests/server/cluster/fleet_support.hpp"

namespace fogbot::fleettest {
namespace {

server::ServerConfig node_config(std::uint32_t id, const scenario::NatsCluster& nats, int first) {
  server::ServerConfig c;
  c.listen = transport::parse_endpoint("127.0.0.1:0");
  c.server_id = id;
  c.view = false;
  c.worker_priority = server::vision::ThreadPriority::normal;
  server::cluster::ClusterConfig cluster;
  cluster.servers = nats.url_list(first);
  cluster.replicas = 3;
  c.cluster = cluster;
  return c;
}

NodeAddress address_of(const server::ServerNode& node, std::uint32_t id) { return NodeAddress{id, node.local_endpoint()}; }

TEST(FleetNode, APickupInProgressSurvivesItsNode) {
  FleetKeys keys("checkpoint", 3);
  scenario::NatsClusterConfig nats_config;
  nats_config.seed = static_cast<std::uint32_t>(::getpid()) * 17 + 1;
  nats_config.name = "nodetest";
  scenario::NatsCluster nats(nats_config);
  transport::asio::io_context io;
  server::ServerNode a(io, node_config(1, nats, 0), keys.ring, server::AccessList{});
  auto b = std::make_unique<server::ServerNode>(io, node_config(2, nats, 1), keys.ring, server::AccessList{});
  server::ServerNode c(io, node_config(3, nats, 2), keys.ring, server::AccessList{});
  ScriptedRobot robot(io, keys.robot, {address_of(*b, 2), address_of(c, 3)}, static_cast<std::uint64_t>(transport::wall_us()));
  robot.pickup_active = true;  // the edge reports its pickup running from the start request on
  ScriptedOperator op(io, keys.op, address_of(a, 1));
  auto tick = [&](std::int64_t now) {
    robot.tick(now);
    op.tick(now);
  };
  // The robot on B; the operator on A, seeing its telemetry (A has B's record), starts a pickup.
  ASSERT_TRUE(run_until(io, tick, [&] { return robot.accepted_at_us() && op.synced() && op.telemetry() >= 5; },
                        std::chrono::seconds(15)));
  ASSERT_TRUE(run_until(io, tick,
                        [&] {
                          op.send(protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
                          io.run_for(std::chrono::milliseconds(50));
                          return b->export_robot(kRobot).pickup.active();
                        },
                        std::chrono::seconds(5)));
  // B checkpoints at the controller's rate (5 Hz): a few steps' worth, some of them stored.
  ASSERT_TRUE(run_until(io, tick,
                        [&] {
                          const nlohmann::json rb = b->report();
                          return rb["cluster"]["checkpoints"]["written"].get<int>() >= 5 &&
                                 rb["cluster"]["kv"]["pickup_writes"]["ok"].get<int>() >= 1;
                        },
                        std::chrono::seconds(5)))
      << b->report()["cluster"]["kv"].dump();
  // The pickup as B last had it: started once, its search under way (no camera frames here).
  const server::PickupCheckpoint at_b = b->export_robot(kRobot).pickup.checkpoint();
  ASSERT_TRUE(at_b.active);

  // B dies without ending the pickup (its last checkpoint stays); the robot moves to C.
  b.reset();
  const std::int64_t killed_us = transport::now_us();
  ASSERT_TRUE(run_until(io, tick, [&] { return robot.attached_node() == 3 && robot.accepted_at_us(); },
                        std::chrono::seconds(5)));
  ASSERT_TRUE(run_until(io, tick, [&] { return c.export_robot(kRobot).pickup.active(); }, std::chrono::seconds(5)))
      << c.report()["cluster"]["checkpoints"].dump();
  // Resumed, not started over: C's pickup began when B's did (one machine, one monotonic clock, so
  // the shift is the measured offset between B and C, a few milliseconds at most), over a second
  // before the kill (the robot's 1 s link time-out), and its commands' numbers go on from B's (a
  // new session's start from 0): from B's last stored checkpoint, at most two steps behind the state
  // taken above (a write or two still under way when B stopped).
  const server::PickupCheckpoint at_c = c.export_robot(kRobot).pickup.checkpoint();
  EXPECT_LT(std::llabs(at_c.started_us - at_b.started_us), 5'000) << at_c.started_us - at_b.started_us;
  EXPECT_LT(at_c.started_us, killed_us);
  ASSERT_GE(at_b.pickup_seq, 3u);
  EXPECT_GE(at_c.pickup_seq + 2, at_b.pickup_seq);
  const nlohmann::json rc = c.report();
  EXPECT_EQ(rc["cluster"]["checkpoints"]["read"], 1);
  EXPECT_EQ(rc["cluster"]["checkpoints"]["resumed"], 1);
  // C runs the resumed pickup: its cloud loop sends the pickup source's drives to the robot.
  const std::size_t before = robot.drives().size();
  ASSERT_TRUE(run_until(io, tick,
                        [&] {
                          for (std::size_t i = before; i < robot.drives().size(); ++i) {
                            if (robot.drives()[i].node == 3 && robot.drives()[i].drive.source == protocol::CommandSource::pickup) return true;
                          }
                          return false;
                        },
                        std::chrono::seconds(3)));

  // The pickup ends at C (the operator cancels): its checkpoint is erased.
  op.send(protocol::Mode{protocol::ModeKind::cancel_pickup, -1, 2});
  ASSERT_TRUE(run_until(io, tick, [&] { return c.report()["cluster"]["checkpoints"]["erased"].get<int>() >= 1; },
                        std::chrono::seconds(5)));
  a.shutdown();
  c.shutdown();
}

}  // namespace
}  // namespace fogbot::fleettest
