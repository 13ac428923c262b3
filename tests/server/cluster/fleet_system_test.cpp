// The fleet through the real programs (docs/fleet.md): three fogbot-server relay nodes on a
// three-server NATS cluster with JetStream, a scripted robot that behaves as the edge does towards
// a fleet, and a scripted operator. An operator on node A drives a robot attached to node B; B is
// killed (SIGKILL) and the robot moves to C; a node cut off from the robot but alive stops acting for
// it once the bucket records the move; a pickup in progress on B is resumed by C after B's kill; a
// NATS server is killed while commands flow.
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <iostream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenario/harness_config.hpp"
#include "scenario/nats_cluster.hpp"
#include "scenario/process.hpp"
#include "tests/server/cluster/fleet_support.hpp"

#ifndef FOGBOT_BIN_DIR
#error "FOGBOT_BIN_DIR must be defined"
#endif

namespace fogbot::fleettest {
namespace {

/// One fogbot-server relay node as a child process.
struct Node {
  std::uint32_t id = 0;
  unsigned short port = scenario::free_udp_port();
  std::string report, log;
  std::unique_ptr<scenario::ChildProcess> process;

  Node(std::uint32_t node_id, const FleetKeys& keys, const std::string& cluster_urls) : id(node_id) {
    report = keys.path("node" + std::to_string(id) + ".json");
    log = keys.path("node" + std::to_string(id) + ".log");
    std::vector<std::string> args{"--listen", "127.0.0.1:" + std::to_string(port), "--keys", keys.path("keys"),
                                  "--server-id", std::to_string(id), "--cluster", cluster_urls, "--no-view",
                                  "--worker-priority", "normal", "--report", report};
    process = std::make_unique<scenario::ChildProcess>(
        scenario::SpawnSpec{"node" + std::to_string(id), std::string(FOGBOT_BIN_DIR) + "/fogbot-server", args, log});
  }
  [[nodiscard]] NodeAddress address() const { return NodeAddress{id, transport::parse_endpoint("127.0.0.1:" + std::to_string(port))}; }
  nlohmann::json stop() {
    process->terminate(std::chrono::milliseconds(5000));
    return read_json(report);
  }
  [[nodiscard]] std::string tail() const {
    std::ifstream in(log);
    const std::string all((std::istreambuf_iterator<char>(in)), {});
    return "--- node " + std::to_string(id) + ":\n" + (all.size() > 3000 ? all.substr(all.size() - 3000) : all);
  }
};

scenario::NatsCluster nats_cluster(std::uint32_t seed) {
  scenario::NatsClusterConfig config;
  config.seed = static_cast<std::uint32_t>(::getpid()) * 13 + seed;
  config.name = "fleettest";
  return scenario::NatsCluster(config);
}

/// The fleet of one test: NATS, nodes 1 (A, the operator's), 2 (B, the robot's first) and 3 (C),
/// node i connected first to NATS server i - 1, the robot and the operator on the test's io.
struct Fleet {
  explicit Fleet(const std::string& name, std::uint32_t seed)
      : keys(name, 3), nats(nats_cluster(seed)), a(1, keys, nats.urls(0)), b(2, keys, nats.urls(1)), c(3, keys, nats.urls(2)),
        robot(io, keys.robot, {b.address(), c.address()}, static_cast<std::uint64_t>(transport::wall_us())),
        op(io, keys.op, a.address()) {}
  void tick(std::int64_t now_us) {
    robot.tick(now_us);
    op.tick(now_us);
  }
  bool run_until(const std::function<bool()>& done, std::chrono::milliseconds limit) {
    return fleettest::run_until(io, [this](std::int64_t now) { tick(now); }, done, limit);
  }
  void run_for(std::chrono::milliseconds d) {
    fleettest::run_until(io, [this](std::int64_t now) { tick(now); }, [] { return false; }, d);
  }
  [[nodiscard]] std::string logs() const { return a.tail() + b.tail() + c.tail(); }
  [[nodiscard]] std::int64_t drives_from(std::uint32_t node, std::int64_t after_us = 0) const {
    std::int64_t n = 0;
    for (const ReceivedDrive& d : robot.drives()) n += d.node == node && d.at_us >= after_us ? 1 : 0;
    return n;
  }
  /// The pickup controller's drives from a node, in order of arrival.
  [[nodiscard]] std::vector<ReceivedDrive> pickup_drives_from(std::uint32_t node) const {
    std::vector<ReceivedDrive> out;
    for (const ReceivedDrive& d : robot.drives()) {
      if (d.node == node && d.drive.source == protocol::CommandSource::pickup) out.push_back(d);
    }
    return out;
  }
  [[nodiscard]] bool told_moved_to(std::uint32_t node) const {
    for (const protocol::Event& e : op.events()) {
      if (e.code == protocol::EventCode::relay_moved && e.text.ends_with("node " + std::to_string(node))) return true;
    }
    return false;
  }

  FleetKeys keys;
  scenario::NatsCluster nats;
  Node a, b, c;
  transport::asio::io_context io;
  ScriptedRobot robot;
  ScriptedOperator op;
};

TEST(Fleet, AnOperatorOnOneNodeDrivesARobotOnAnotherAndFollowsItWhenItsNodeIsKilled) {
  Fleet f("failover", 1);
  f.op.driving = true;
  // The robot attaches to B; the operator, on A, drives it over the cluster and sees its telemetry.
  ASSERT_TRUE(f.run_until([&] { return f.drives_from(2) >= 20 && f.op.telemetry() >= 10; }, std::chrono::seconds(12)))
      << "drives from B: " << f.drives_from(2) << ", telemetry at the operator: " << f.op.telemetry() << "\n" << f.logs();
  // Every drive came from B, its origin time mapped through two clock offsets (operator -> A,
  // A -> B) on one machine's clock: within a few milliseconds of its arrival, never in the future.
  for (const ReceivedDrive& d : f.robot.drives()) {
    EXPECT_EQ(d.node, 2u);
    EXPECT_LT(d.at_us - d.drive.origin_time_us, 50'000);
    EXPECT_GT(d.at_us - d.drive.origin_time_us, -5'000);
  }
  // A list request to A: the robot, on node 2, online (once A has had B's 1 Hz health summary).
  std::uint32_t request_id = 0;
  ASSERT_TRUE(f.run_until(
      [&] {
        if (f.op.list() && f.op.list()->count >= 1 && f.op.list()->entries[0].state == protocol::RobotLinkState::online) {
          return true;
        }
        f.op.send(protocol::ListRequest{++request_id, 0});
        f.run_for(std::chrono::milliseconds(200));
        return false;
      },
      std::chrono::seconds(4)));
  ASSERT_GE(f.op.list()->count, 1);
  EXPECT_EQ(f.op.list()->entries[0].robot_id, kRobot);
  EXPECT_EQ(f.op.list()->entries[0].node_id, 2u);
  EXPECT_EQ(f.op.list()->entries[0].state, protocol::RobotLinkState::online);

  // kill -9 of B. The robot falls silent on it for its 1 s link time-out, says hello to C with the
  // next epoch, C records the attachment, A follows and tells its operator, and drives resume.
  f.b.process->send_signal(SIGKILL);
  const std::int64_t killed_us = transport::now_us();
  ASSERT_TRUE(f.run_until([&] { return f.drives_from(3) >= 10; }, std::chrono::seconds(8))) << f.logs();
  std::int64_t first_from_c = 0;
  for (const ReceivedDrive& d : f.robot.drives()) {
    if (d.node == 3) {
      first_from_c = d.at_us;
      break;
    }
  }
  const double control_back_s = static_cast<double>(first_from_c - killed_us) * 1e-6;
  std::cout << "failover: control back " << control_back_s << " s after the kill of the robot's node" << std::endl;
  RecordProperty("control_back_s", std::to_string(control_back_s));
  EXPECT_LT(control_back_s, 2.0);  // docs/fleet.md's target, the robot's 1 s link time-out included
  ASSERT_TRUE(f.run_until([&] { return f.told_moved_to(3); }, std::chrono::seconds(3)));
  EXPECT_EQ(f.robot.attached_node(), 3u);

  const nlohmann::json ra = f.a.stop(), rc = f.c.stop();
  ASSERT_TRUE(ra.contains("cluster")) << f.logs();
  EXPECT_GT(ra["cluster"]["routes"]["to_cluster_down"].get<int>(), 0);
  EXPECT_GT(ra["cluster"]["routes"]["up_delivered"].get<int>(), 0);
  EXPECT_GE(ra["cluster"]["attach"]["relay_moved_sent"].get<int>(), 1);
  EXPECT_GE(rc["cluster"]["attach"]["won"].get<int>(), 1);
  EXPECT_GT(rc["cluster"]["routes"]["remote_commands"].get<int>(), 0);
  EXPECT_EQ(rc["cluster"]["envelopes"]["rejected"].size(), 0u) << rc["cluster"]["envelopes"].dump();
}

TEST(Fleet, ANodeCutOffFromItsRobotStopsActingForItOnceTheBucketRecordsTheMove) {
  Fleet f("partition", 2);
  f.op.driving = true;
  // Driven through B, and A showing its operator B's telemetry (A has B's record: the move below
  // is one A can see).
  ASSERT_TRUE(f.run_until([&] { return f.drives_from(2) >= 20 && f.op.telemetry() >= 10; }, std::chrono::seconds(12)))
      << f.logs();
  // Cut off from B (B is alive and still relays A's drives towards the robot), the robot says
  // hello to C at once, with the next epoch.
  f.robot.cut_off_and_move(transport::now_us());
  ASSERT_TRUE(f.run_until([&] { return f.robot.accepted_at_us().has_value(); }, std::chrono::seconds(5))) << f.logs();
  const std::int64_t accepted_at_c = *f.robot.accepted_at_us();
  // Long enough for B's robot session to expire by itself (3 s): it must have stopped well before.
  f.run_for(std::chrono::milliseconds(3500));
  const auto last_from_b = f.robot.last_datagram_from(2);
  ASSERT_TRUE(last_from_b.has_value());
  const double b_stopped_after_s = static_cast<double>(*last_from_b - accepted_at_c) * 1e-6;
  std::cout << "partition: node B sent its last datagram " << b_stopped_after_s << " s after C accepted the robot"
            << std::endl;
  // B learns of the move from C's record, a JetStream write replicated on three servers: a few
  // milliseconds on an idle machine, 1.23 s once in a clean-clone run on two busy cores. It must come
  // well before B's own 3 s session expiry (that it was the record, not the expiry, is checked
  // below); that the robot obeyed nothing of B after the move is the edge's, checked through the
  // real programs in FleetSystem.AfterAPartitionNothingOfTheOldNodeIsObeyed.
  EXPECT_LT(b_stopped_after_s, 2.0);
  EXPECT_GT(f.drives_from(3, accepted_at_c), 0);
  EXPECT_TRUE(f.told_moved_to(3));
  const nlohmann::json rb = f.b.stop();
  ASSERT_TRUE(rb.contains("cluster")) << f.logs();
  EXPECT_EQ(rb["cluster"]["attach"]["superseded_robots"], 1);
  EXPECT_EQ(rb["cluster"]["routes"]["robots_released"], 1);
  EXPECT_EQ(rb["sessions"]["expired"], 0);  // released, not expired
}

TEST(Fleet, APickupInProgressIsResumedByTheNextNodeWhenItsNodeIsKilled) {
  Fleet f("pickup", 4);
  f.robot.pickup_active = true;  // the edge reports its pickup running from the start request on
  ASSERT_TRUE(f.run_until([&] { return f.robot.accepted_at_us() && f.op.synced() && f.op.telemetry() >= 5; },
                          std::chrono::seconds(12)))
      << f.logs();
  // The operator on A starts a pickup of the robot on B (one request, repeated as the console does
  // until it acts: B's relay acts on its number once).
  ASSERT_TRUE(f.run_until(
      [&] {
        f.op.send(protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
        f.run_for(std::chrono::milliseconds(50));
        return !f.pickup_drives_from(2).empty();
      },
      std::chrono::seconds(5)))
      << f.logs();
  // Two seconds of B's pickup: ten 5 Hz controller steps, each checkpointed (a write takes a few
  // milliseconds: docs/fleet.md, "Measured").
  const std::int64_t pickup_started_us = f.pickup_drives_from(2).front().at_us;
  ASSERT_TRUE(f.run_until([&] { return f.pickup_drives_from(2).back().at_us - pickup_started_us >= 2'000'000; },
                          std::chrono::seconds(5)));

  // kill -9 of B mid-pickup. The robot moves to C after its 1 s link time-out; C reads B's last
  // checkpoint when it accepts the robot and resumes it at the robot's first telemetry.
  f.b.process->send_signal(SIGKILL);
  const std::int64_t killed_us = transport::now_us();
  const std::uint64_t last_seq_at_b = f.pickup_drives_from(2).back().drive.origin_seq;
  ASSERT_TRUE(f.run_until([&] { return f.pickup_drives_from(3).size() >= 5; }, std::chrono::seconds(8))) << f.logs();
  const std::vector<ReceivedDrive> from_c = f.pickup_drives_from(3);
  const double resumed_after_s = static_cast<double>(from_c.front().at_us - killed_us) * 1e-6;
  std::cout << "pickup failover: C's first pickup command " << resumed_after_s << " s after the kill of B" << std::endl;
  RecordProperty("pickup_resumed_s", std::to_string(resumed_after_s));
  // The robot's 1 s link time-out, the hello, a checkpoint read and one 5 Hz step.
  EXPECT_LT(resumed_after_s, 2.5);
  // Resumed, not started over: nobody asked C to start a pickup, and its commands' numbers go on
  // from B's (a pickup session numbers its steps from 1). B sent about ten; C's first is one after
  // B's last stored checkpoint: at most one after B's last, at least three before it (a write or two
  // still under way at the kill).
  ASSERT_GE(last_seq_at_b, 8u);
  EXPECT_LE(from_c.front().drive.origin_seq, last_seq_at_b + 1);
  EXPECT_GE(from_c.front().drive.origin_seq, last_seq_at_b - 3);
  for (std::size_t i = 1; i < from_c.size(); ++i) EXPECT_GT(from_c[i].drive.origin_seq, from_c[i - 1].drive.origin_seq);

  const nlohmann::json rc = f.c.stop();
  ASSERT_TRUE(rc.contains("cluster")) << f.logs();
  EXPECT_EQ(rc["cluster"]["checkpoints"]["read"], 1) << rc["cluster"]["checkpoints"].dump();
  EXPECT_EQ(rc["cluster"]["checkpoints"]["resumed"], 1) << rc["cluster"]["checkpoints"].dump();
  EXPECT_EQ(rc["cluster"]["checkpoints"]["restore_failed"], 0);
  EXPECT_EQ(rc["pickups"]["started"], 0);  // C started none: it resumed B's
  EXPECT_GE(rc["cluster"]["checkpoints"]["written"].get<int>(), 1);  // and went on checkpointing it
}

TEST(Fleet, LosingANatsServerDoesNotStopARobotThatIsDriven) {
  Fleet f("natsloss", 3);
  f.op.driving = true;
  ASSERT_TRUE(f.run_until([&] { return f.drives_from(2) >= 20; }, std::chrono::seconds(12))) << f.logs();
  auto gap_around = [&](int server) {
    const std::int64_t before = transport::now_us();
    f.run_for(std::chrono::milliseconds(500));
    f.nats.kill(server);
    f.run_for(std::chrono::milliseconds(3000));
    return longest_drive_gap_us(f.robot.drives(), before, transport::now_us());
  };
  // NATS server 1 carries B, the robot's node (its subscription moves); server 0 carries A, the
  // operator's node (its publishes wait in cnats' reconnect buffer).
  const std::int64_t gap_robot_node_us = gap_around(1);
  f.nats.start(1);
  // Waited for in short steps: the robot and the operator keep running meanwhile.
  ASSERT_TRUE(f.run_until([&] { return f.nats.wait_ready(std::chrono::milliseconds(100)); }, std::chrono::seconds(10)));
  const std::int64_t gap_operator_node_us = gap_around(0);
  std::cout << "nats server loss: longest drive gap " << gap_robot_node_us / 1000 << " ms (the robot's node's server), "
            << gap_operator_node_us / 1000 << " ms (the operator's node's server)" << std::endl;
  RecordProperty("gap_robot_node_ms", std::to_string(gap_robot_node_us / 1000));
  RecordProperty("gap_operator_node_ms", std::to_string(gap_operator_node_us / 1000));
  EXPECT_EQ(f.robot.attached_node(), 2u);  // never moved: its node stayed in touch
  // Not stopped: the edge's teleop window (250 ms at its tightest) never expired.
  EXPECT_LT(gap_robot_node_us, 250'000);
  EXPECT_LT(gap_operator_node_us, 250'000);
  const nlohmann::json ra = f.a.stop(), rb = f.b.stop();
  EXPECT_GE(ra["cluster"]["reconnects"].get<int>(), 1);
  EXPECT_GE(rb["cluster"]["reconnects"].get<int>(), 1);
}

}  // namespace
}  // namespace fogbot::fleettest
