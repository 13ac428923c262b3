// Relay nodes in-process (ServerNode with a cluster configuration) on a real NATS cluster: a pickup
// in progress on node B is checkpointed at the controller's rate and resumed by node C when the
// robot moves there. The checkpoint codec is a stub of the test's own (the fleet only stores,
// signs, ages and routes its bytes): it checks the plumbing and the clock shift the node passes.
#include <unistd.h>

#include <atomic>
#include <cstring>

#include <gtest/gtest.h>

#include "scenario/nats_cluster.hpp"
#include "server/server_node.hpp"
#include "tests/server/cluster/fleet_support.hpp"

namespace fogbot::fleettest {
namespace {

using server::RobotCloudState;

/// A codec that keeps only the robot's id and whether its pickup ran, and rebuilds a started
/// pickup from that. It remembers the shift it was asked to apply.
class StubCodec : public server::cluster::CheckpointCodec {
 public:
  explicit StubCodec(server::PickupSessionConfig config) : config_(std::move(config)) {}
  [[nodiscard]] std::vector<std::uint8_t> encode(const RobotCloudState& state) const override {
    ++encoded;
    std::vector<std::uint8_t> bytes(5);
    std::memcpy(bytes.data(), &state.robot_id, 4);
    bytes[4] = state.pickup.active() ? 1 : 0;
    return bytes;
  }
  [[nodiscard]] std::optional<RobotCloudState> restore(std::span<const std::uint8_t> bytes,
                                                       std::int64_t delta_us) const override {
    if (bytes.size() != 5 || bytes[4] != 1) return std::nullopt;
    std::uint32_t robot_id = 0;
    std::memcpy(&robot_id, bytes.data(), 4);
    shift_us = delta_us;
    ++restored;
    RobotCloudState state{robot_id, {}, server::PickupSession(robot_id, config_), {}};
    server::PickupOutput ignored;
    state.pickup.start(transport::now_us(), ignored);
    return state;
  }
  mutable std::atomic<int> encoded{0}, restored{0};
  mutable std::atomic<std::int64_t> shift_us{0};

 private:
  server::PickupSessionConfig config_;
};

server::ServerConfig node_config(std::uint32_t id, const scenario::NatsCluster& nats, int first,
                                 std::shared_ptr<const StubCodec> codec) {
  server::ServerConfig c;
  c.listen = transport::parse_endpoint("127.0.0.1:0");
  c.server_id = id;
  c.view = false;
  c.worker_priority = server::vision::ThreadPriority::normal;
  server::cluster::ClusterConfig cluster;
  cluster.servers = nats.url_list(first);
  cluster.replicas = 3;
  c.cluster = cluster;
  c.checkpoint_codec = std::move(codec);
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
  const server::ServerConfig defaults;
  auto codec = std::make_shared<StubCodec>(server::relay_config(defaults).pickup);
  server::ServerNode a(io, node_config(1, nats, 0, codec), keys.ring, server::AccessList{});
  auto b = std::make_unique<server::ServerNode>(io, node_config(2, nats, 1, codec), keys.ring, server::AccessList{});
  server::ServerNode c(io, node_config(3, nats, 2, codec), keys.ring, server::AccessList{});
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
  // B checkpoints at the controller's rate (5 Hz): a few steps' worth.
  ASSERT_TRUE(run_until(io, tick, [&] { return codec->encoded >= 5; }, std::chrono::seconds(5)));
  const nlohmann::json rb = b->report();
  EXPECT_GE(rb["cluster"]["checkpoints"]["written"].get<int>(), 5);
  EXPECT_GE(rb["cluster"]["kv"]["pickup_writes"]["ok"].get<int>(), 1) << rb["cluster"]["kv"].dump();

  // B dies without ending the pickup (its last checkpoint stays); the robot moves to C.
  b.reset();
  ASSERT_TRUE(run_until(io, tick, [&] { return robot.attached_node() == 3 && robot.accepted_at_us(); },
                        std::chrono::seconds(5)));
  ASSERT_TRUE(run_until(io, tick, [&] { return c.export_robot(kRobot).pickup.active(); }, std::chrono::seconds(5)))
      << c.report()["cluster"]["checkpoints"].dump();
  EXPECT_EQ(codec->restored, 1);
  // One machine, one monotonic clock: the shift is the measured offset between B and C, about 0.
  EXPECT_LT(std::llabs(codec->shift_us), 5'000) << codec->shift_us;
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
