// Relay in cluster mode (docs/fleet.md): an operator's command for a robot attached to another
// node goes to the fleet in this node's clock; another node's operator's command is judged here
// with the node-to-node clock; a robot watched from other nodes has its traffic sent up; a robot
// that attached elsewhere is released silently. Without cluster mode none of it happens.
#include <gtest/gtest.h>

#include "server/relay.hpp"
#include "tests/server/relay_rig.hpp"

namespace fogbot::server {
namespace {

using namespace testing;
using protocol::CommandSource;

constexpr std::int64_t kOperatorAheadUs = 1'000'000;

RelayConfig cluster_config() {
  RelayConfig c;
  c.cluster = true;
  return c;
}

/// A clock that maps another node's times: that node's clock runs offset_us ahead of ours.
protocol::ClockSync node_clock(std::int64_t now_us, std::int64_t offset_us) {
  protocol::ClockSync clock;
  const std::int64_t t0 = now_us - 2'000, t1 = t0 + 1'000 + offset_us;
  clock.add(t0, t1, t1, now_us);
  return clock;
}

TEST(RelayCluster, AnOperatorsCommandForARobotElsewhereGoesToTheFleetInThisNodesClock) {
  RelayRig rig(AccessList{}, cluster_config());
  rig.op(kOperator, kRobot);  // robot 10 has no session here: it is attached to another node
  rig.sync(kOperator, kOperatorAheadUs);
  const std::int64_t origin = rig.now + kOperatorAheadUs - 40'000;  // sent 40 ms ago, operator's clock
  rig.deliver(kOperator, protocol::Drive{CommandSource::pickup, true, 300, 0.4f, 0, 0, 5, origin});
  ASSERT_EQ(rig.out.cluster.size(), 1u);
  const ClusterOutgoing& sent = rig.out.cluster[0];
  EXPECT_EQ(sent.route, ClusterRoute::down);
  EXPECT_EQ(sent.robot_id, kRobot);
  EXPECT_EQ(sent.peer_id, kOperator);
  const auto& drive = std::get<protocol::Drive>(sent.message);
  EXPECT_EQ(drive.source, CommandSource::teleop);  // an operator only ever speaks for teleop
  EXPECT_EQ(drive.origin_seq, 5u);
  // Operator clock 1 s ahead: the origin is 40 ms before now on this node's clock (within the
  // offset estimate's error, here none: the sync had a symmetric round trip).
  EXPECT_EQ(drive.origin_time_us, rig.now - 40'000);
  EXPECT_TRUE(rig.out.messages.empty());
  EXPECT_EQ(rig.relay.counters().to_cluster_down, 1u);
  EXPECT_EQ(rig.relay.counters().no_robot, 0u);
}

TEST(RelayCluster, AnUnsyncedOperatorsDriveIsNotSentOnButItsStopAndPickupRequestAre) {
  RelayRig rig(AccessList{}, cluster_config());
  rig.op(kOperator, kRobot);
  rig.deliver(kOperator, protocol::Drive{CommandSource::teleop, true, 300, 0.4f, 0, 0, 1, 123});
  EXPECT_TRUE(rig.out.cluster.empty());
  EXPECT_EQ(rig.relay.counters().unsynced_drives, 1u);
  rig.deliver(kOperator, protocol::Stop{CommandSource::teleop, 0, 2, 123});
  rig.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 3});
  ASSERT_EQ(rig.out.cluster.size(), 2u);
  EXPECT_TRUE(std::holds_alternative<protocol::Stop>(rig.out.cluster[0].message));
  // The pickup runs at the robot's node: the request goes there once, no pickup starts here.
  EXPECT_TRUE(std::holds_alternative<protocol::Mode>(rig.out.cluster[1].message));
  EXPECT_EQ(rig.relay.counters().pickups_started, 0u);
}

TEST(RelayCluster, ARemoteOperatorsCommandIsMappedWithTheNodeClock) {
  RelayRig rig(AccessList{}, cluster_config());
  rig.robot(kRobot);
  rig.sync(kRobot, -500'000);
  // The operator's node runs 3 s ahead; the command was stamped there 30 ms before now.
  const protocol::ClockSync clock = node_clock(rig.now, 3'000'000);
  rig.relay.on_remote_command(kOperator, kRobot,
                              protocol::Drive{CommandSource::pickup, true, 300, 0.3f, 0, 0, 9, rig.now + 3'000'000 - 30'000},
                              clock, rig.now, rig.out);
  const auto drives = all_of<protocol::Drive>(rig.out.messages, kRobot);
  ASSERT_EQ(drives.size(), 1u);
  EXPECT_EQ(drives[0].origin_time_us, rig.now - 30'000);  // never reset to "now": its age is kept
  EXPECT_EQ(drives[0].source, CommandSource::teleop);
  EXPECT_EQ(drives[0].origin_seq, 9u);
  EXPECT_TRUE(rig.out.cluster.empty());  // a remote command is never sent on again
  EXPECT_EQ(rig.relay.counters().remote_commands, 1u);
}

TEST(RelayCluster, ARemoteDriveWithoutANodeClockIsDroppedAndCounted) {
  RelayRig rig(AccessList{}, cluster_config());
  rig.robot(kRobot);
  rig.relay.on_remote_command(kOperator, kRobot, protocol::Drive{CommandSource::teleop, true, 300, 0.3f, 0, 0, 1, 5},
                              protocol::ClockSync{}, rig.now, rig.out);
  EXPECT_TRUE(rig.out.messages.empty());
  EXPECT_EQ(rig.relay.counters().unsynced_drives, 1u);
}

TEST(RelayCluster, ARemoteOperatorStartsThePickupWhereTheRobotIs) {
  RelayRig rig(AccessList{}, cluster_config());
  rig.robot(kRobot);
  const protocol::ClockSync clock = node_clock(rig.now, 0);
  const protocol::Mode start{protocol::ModeKind::start_pickup, -1, 4};
  rig.relay.on_remote_command(kOperator, kRobot, start, clock, rig.now, rig.out);
  rig.relay.on_remote_command(kOperator, kRobot, start, clock, rig.now, rig.out);  // a copy: ignored
  EXPECT_TRUE(rig.relay.pickup_active(kRobot));
  EXPECT_EQ(rig.relay.counters().pickups_started, 1u);
  // The first request goes out 3 times (stop_copies), the operator's own copy once more: 4.
  EXPECT_EQ(all_of<protocol::Mode>(rig.out.messages, kRobot).size(), 4u);
  // Its e-stop ends the pickup before it is forwarded.
  rig.take();
  rig.relay.on_remote_command(kOperator, kRobot, protocol::EStop{0, rig.now}, clock, rig.now, rig.out);
  EXPECT_FALSE(rig.relay.pickup_active(kRobot));
  EXPECT_EQ(all_of<protocol::EStop>(rig.out.messages, kRobot).size(), 1u);
}

TEST(RelayCluster, AWatchedRobotsTrafficAlsoGoesUpOnce) {
  RelayRig rig(AccessList{}, cluster_config());
  rig.robot(kRobot);
  rig.op(kSecondOperator, kRobot);  // one local operator too
  EXPECT_FALSE(rig.relay.has_operators(kOtherRobot));
  rig.relay.set_remote_operators(kRobot, true);
  rig.deliver(kRobot, protocol::Telemetry{});
  EXPECT_EQ(all_of<protocol::Telemetry>(rig.out.messages, kSecondOperator).size(), 1u);
  ASSERT_EQ(rig.out.cluster.size(), 1u);
  EXPECT_EQ(rig.out.cluster[0].route, ClusterRoute::up);
  EXPECT_EQ(rig.out.cluster[0].robot_id, kRobot);
  rig.take();
  rig.relay.set_remote_operators(kRobot, false);
  rig.deliver(kRobot, protocol::Telemetry{});
  EXPECT_TRUE(rig.out.cluster.empty());
  // Watched only from elsewhere, a robot has operators (its camera view is encoded).
  rig.robot(kOtherRobot);
  rig.relay.set_remote_operators(kOtherRobot, true);
  EXPECT_TRUE(rig.relay.has_operators(kOtherRobot));
}

TEST(RelayCluster, ARobotAttachedElsewhereIsReleasedSilently) {
  RelayRig rig(AccessList{}, cluster_config());
  rig.robot(kRobot);
  rig.op(kOperator, kRobot);
  rig.sync(kOperator, 0);
  rig.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  ASSERT_TRUE(rig.relay.pickup_active(kRobot));
  rig.take();
  EXPECT_TRUE(rig.relay.release_robot(kRobot, rig.now, rig.out));
  EXPECT_TRUE(rig.out.messages.empty());  // no stop, no cancel, no status: the robot obeys another node
  EXPECT_EQ(rig.out.forgotten, (std::vector<std::uint32_t>{kRobot}));
  EXPECT_FALSE(rig.relay.pickup_active(kRobot));
  EXPECT_EQ(rig.relay.sessions().find(kRobot), nullptr);
  rig.take();
  // Its final status is not repeated from here either.
  rig.relay.on_cloud_tick(rig.now, rig.out);
  EXPECT_TRUE(rig.out.messages.empty());
  // The operator stays; its commands now go to the fleet.
  rig.deliver(kOperator, protocol::Stop{CommandSource::teleop, 0, 2, rig.now});
  EXPECT_EQ(rig.out.cluster.size(), 1u);
  EXPECT_FALSE(rig.relay.release_robot(kRobot, rig.now, rig.out));
  EXPECT_EQ(rig.relay.counters().robots_released, 1u);
}

TEST(RelayCluster, AnExpiredOperatorOfARobotElsewhereSendsItsStopToTheFleet) {
  RelayRig rig(AccessList{}, cluster_config());
  rig.op(kOperator, kRobot);
  rig.op(kSecondOperator, kRobot);  // watches only: its expiry stops nothing
  rig.deliver(kOperator, protocol::Stop{CommandSource::teleop, 0, 1, rig.now});  // drove
  rig.take();
  rig.now += 3'200'000;  // past the 3 s session time-out; the expiry check runs every 100 ms
  rig.relay.on_service_tick(rig.now, rig.out);
  ASSERT_EQ(rig.out.cluster.size(), 1u);
  EXPECT_EQ(rig.out.cluster[0].peer_id, kOperator);
  const auto& stop = std::get<protocol::Stop>(rig.out.cluster[0].message);
  EXPECT_EQ(stop.source, CommandSource::teleop);
  EXPECT_EQ(stop.origin_time_us, rig.now);
}

TEST(RelayCluster, ARemoteOperatorThatDroveStopsTheRobotAtOnceWhenGone) {
  RelayRig rig(AccessList{}, cluster_config());
  rig.robot(kRobot);
  const protocol::ClockSync clock = node_clock(rig.now, 0);
  rig.relay.on_remote_command(kOperator, kRobot, protocol::Stop{CommandSource::teleop, 0, 1, rig.now}, clock, rig.now,
                              rig.out);
  rig.take();
  // Operator 101 only watched, operator 100 drove: only 100's going stops the robot, and only once.
  rig.relay.on_remote_operator_gone(kSecondOperator, kRobot, rig.now, rig.out);
  EXPECT_TRUE(rig.out.messages.empty());
  rig.relay.on_remote_operator_gone(kOperator, kRobot, rig.now, rig.out);
  const auto stops = all_of<protocol::Stop>(rig.out.messages, kRobot);
  ASSERT_EQ(stops.size(), 1u);
  EXPECT_EQ(stops[0].origin_time_us, rig.now);
  rig.take();
  rig.relay.on_remote_operator_gone(kOperator, kRobot, rig.now, rig.out);
  rig.relay.on_remote_operator_gone(kOperator, kOtherRobot, rig.now, rig.out);  // not here: nothing
  EXPECT_TRUE(rig.out.messages.empty());
}

TEST(RelayCluster, WithoutClusterModeNothingGoesToTheFleet) {
  RelayRig rig;
  rig.op(kOperator, kRobot);
  rig.sync(kOperator, kOperatorAheadUs);
  rig.deliver(kOperator, protocol::Drive{CommandSource::teleop, true, 300, 0.4f, 0, 0, 5, rig.now + kOperatorAheadUs});
  rig.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 3});
  EXPECT_TRUE(rig.out.cluster.empty());
  EXPECT_EQ(rig.relay.counters().no_robot, 1u);  // the drive; a start for an absent robot is not counted
  rig.now += 3'200'000;
  rig.relay.on_service_tick(rig.now, rig.out);
  EXPECT_TRUE(rig.out.cluster.empty());
}

}  // namespace
}  // namespace fogbot::server
