// The command unit when the edge attaches to another relay node (on_relay_moved): the new node's
// pickup commands are not mistaken for old ones, nothing sent before the move acts after it, the
// move stops the robot like a link loss, and a request that acted is not repeated.
#include "edge_agent/core/command_unit.hpp"

#include <gtest/gtest.h>

#include "tests/edge_agent/core/harness.hpp"

namespace fogbot::edge {
namespace {

using test::drive;

constexpr int64_t kTick = 5000;
constexpr float kPickupSpeed = 0.2F;

// The old node's pickup: drives at 5 Hz (sent 1 ms before arrival), seq 1..11 from 0 to 2 s. Then
// the node dies: silence until the move at 3 s; the new node's first datagram (its hello ack) at
// 3.05 s brings the link back up.
struct MoveRig {
  CommandUnit unit{EdgeConfig{}};
  static constexpr int64_t kMove = 3'000'000;
  static constexpr int64_t kLinkUp = 3'050'000;

  void old_node_pickup() {
    uint64_t seq = 0;
    for (int64_t t = 0; t <= 2'000'000; t += kTick) {
      if (t % 200'000 == 0) {
        EXPECT_EQ(unit.on_drive(drive(Source::pickup, ++seq, t - 1000, kPickupSpeed), t), DriveVerdict::accepted);
      }
      unit.tick(t);
    }
    for (int64_t t = 2'000'000 + kTick; t < kMove; t += kTick) unit.tick(t);
  }
  // Ticks from `from` to `to`, returning the last output.
  TickOutput run(int64_t from, int64_t to) {
    TickOutput out;
    for (int64_t t = from; t <= to; t += kTick) out = unit.tick(t);
    return out;
  }
};

TEST(CommandUnitRelayMove, TheNewNodesPickupCommandsDriveThoughTheirSequenceIsLower) {
  MoveRig rig;
  rig.old_node_pickup();
  rig.unit.on_relay_moved(MoveRig::kMove);
  rig.unit.on_link_state(true, MoveRig::kLinkUp);
  // The new node resumes from a checkpoint one step old: seq 10, 11, 12 ... where the old node had
  // reached 11. Sent after the link came back, they drive.
  const int64_t t = 3'200'000;
  EXPECT_EQ(rig.unit.on_drive(drive(Source::pickup, 10, t - 1000, kPickupSpeed), t), DriveVerdict::accepted);
  const TickOutput out = rig.run(t, t + 150'000);
  EXPECT_EQ(out.active_source, Source::pickup);
  EXPECT_GT(out.setpoint.linear_mps, 0.0F);
}

TEST(CommandUnitRelayMove, APickupStartedAnewOnTheNewNodeDrivesFromSequenceOne) {
  MoveRig rig;
  rig.old_node_pickup();
  rig.unit.on_relay_moved(MoveRig::kMove);
  rig.unit.on_link_state(true, MoveRig::kLinkUp);
  EXPECT_EQ(rig.unit.on_drive(drive(Source::pickup, 1, 3'199'000, kPickupSpeed), 3'200'000), DriveVerdict::accepted);
  EXPECT_EQ(rig.unit.on_drive(drive(Source::pickup, 2, 3'399'000, kPickupSpeed), 3'400'000), DriveVerdict::accepted);
}

TEST(CommandUnitRelayMove, WithoutTheMoveTheSameCommandsWouldLookOld) {
  // The same history with only a link loss and return (a single server's restart): seq 10 and 1 after
  // 11 were seen already (the 64-seq window holds 1..11) and never drive. This is why the move
  // restarts the sequence state.
  MoveRig rig;
  rig.old_node_pickup();
  rig.unit.on_link_state(false, MoveRig::kMove);
  rig.unit.on_link_state(true, MoveRig::kLinkUp);
  EXPECT_EQ(rig.unit.on_drive(drive(Source::pickup, 10, 3'199'000, kPickupSpeed), 3'200'000), DriveVerdict::duplicated);
  EXPECT_EQ(rig.unit.on_drive(drive(Source::pickup, 1, 3'399'000, kPickupSpeed), 3'400'000), DriveVerdict::duplicated);
}

TEST(CommandUnitRelayMove, TheOldNodesLastStopDoesNotFenceTheNewNode) {
  MoveRig rig;
  rig.old_node_pickup();
  rig.unit.on_stop(Source::pickup, 500, 2'500'000);  // the old node's stops at the end of a step
  rig.unit.on_relay_moved(MoveRig::kMove);
  rig.unit.on_link_state(true, MoveRig::kLinkUp);
  EXPECT_EQ(rig.unit.on_drive(drive(Source::pickup, 12, 3'199'000, kPickupSpeed), 3'200'000), DriveVerdict::accepted);
}

TEST(CommandUnitRelayMove, NothingSentBeforeTheMoveActsAfterIt) {
  MoveRig rig;
  rig.old_node_pickup();
  rig.unit.on_relay_moved(MoveRig::kMove);
  rig.unit.on_link_state(true, MoveRig::kLinkUp);
  // Commands sent before the move (10 ms before, and at the move itself), whatever their seq and
  // however fresh by their TTL, arrive through the new node after the link is up: fenced.
  EXPECT_EQ(rig.unit.on_drive(drive(Source::pickup, 40, MoveRig::kMove - 10'000, kPickupSpeed), 3'100'000),
            DriveVerdict::fenced);
  EXPECT_EQ(rig.unit.on_drive(drive(Source::teleop, 7'000, MoveRig::kMove, 0.5F), 3'100'000), DriveVerdict::fenced);
  const TickOutput out = rig.run(3'100'000, 3'300'000);
  EXPECT_FALSE(out.active_source.has_value());
  EXPECT_FLOAT_EQ(out.setpoint.linear_mps, 0.0F);
  EXPECT_EQ(rig.unit.source_status(Source::pickup).fenced, 1u);
  EXPECT_EQ(rig.unit.source_status(Source::teleop).fenced, 1u);
}

TEST(CommandUnitRelayMove, TheMoveStopsTheRobotAsALinkLossDoesUntilTheNewNodeIsHeard) {
  CommandUnit unit{EdgeConfig{}};
  uint64_t seq = 0;
  TickOutput out;
  for (int64_t t = 0; t <= 1'000'000; t += kTick) {
    if (t % 20'000 == 0) unit.on_drive(drive(Source::teleop, ++seq, t - 1000, 0.5F), t);
    out = unit.tick(t);
  }
  ASSERT_GT(out.setpoint.linear_mps, 0.3F);
  const int64_t move = 1'000'000 + kTick;
  unit.on_relay_moved(move);
  out = unit.tick(move);
  ASSERT_GE(out.event_count, 1u);
  EXPECT_EQ(out.events[0].kind, EdgeEvent::link_lost);
  EXPECT_EQ(out.state, LivenessState::link_lost);
  // Drives sent after the move but before the new node is heard are blocked, and the set-point only
  // falls (the ramp-down while balancing).
  float previous = out.setpoint.linear_mps;
  for (int64_t t = move + kTick; t <= 2'000'000; t += kTick) {
    if (t % 20'000 == 0) {
      EXPECT_EQ(unit.on_drive(drive(Source::teleop, ++seq, t - 1000, 0.5F), t), DriveVerdict::fenced);
    }
    out = unit.tick(t);
    EXPECT_LE(out.setpoint.linear_mps, previous);
    previous = out.setpoint.linear_mps;
  }
  EXPECT_FLOAT_EQ(out.setpoint.linear_mps, 0.0F);
  // The new node is heard: a fresh deadman drive moves the robot again.
  unit.on_link_state(true, 2'000'000);
  EXPECT_EQ(unit.on_drive(drive(Source::teleop, ++seq, 2'019'000, 0.5F), 2'020'000), DriveVerdict::accepted);
  EXPECT_EQ(unit.tick(2'020'000).active_source, Source::teleop);
}

TEST(CommandUnitRelayMove, ARequestThatActedDoesNotActAgainThroughTheNewNode) {
  CommandUnit unit{EdgeConfig{}};
  ASSERT_TRUE(unit.on_arm(ArmRequest::grasp, 3));
  unit.on_relay_moved(1'000'000);
  unit.on_link_state(true, 1'100'000);
  // The new node repeats the checkpointed grasp with its id 3: the arms are not asked twice.
  EXPECT_FALSE(unit.on_arm(ArmRequest::grasp, 3));
  EXPECT_EQ(unit.tick(1'100'000).arm.seq, 1u);
  EXPECT_TRUE(unit.on_arm(ArmRequest::release, 4));
}

TEST(CommandUnitRelayMove, TheSequenceCountsOfTheOldNodeAreKept) {
  CommandUnit unit{EdgeConfig{}};
  // Seq 1, 2, 5: two lost at the old node.
  for (uint64_t seq : {1u, 2u, 5u}) {
    const int64_t t = static_cast<int64_t>(seq) * 20'000;
    unit.on_drive(drive(Source::teleop, seq, t - 1000, 0.1F), t);
  }
  unit.on_relay_moved(200'000);
  unit.on_link_state(true, 250'000);
  // Seq 10, 12 at the new node: one more lost; the first seq of a node loses nothing.
  unit.on_drive(drive(Source::teleop, 10, 299'000, 0.1F), 300'000);
  unit.on_drive(drive(Source::teleop, 12, 339'000, 0.1F), 340'000);
  EXPECT_EQ(unit.source_status(Source::teleop).lost, 3u);
  EXPECT_EQ(unit.source_status(Source::teleop).received, 5u);
}

}  // namespace
}  // namespace fogbot::edge
