// The command unit's arm and mode requests: which copies act, the e-stop's hold on the arms, and the
// pickup's activity (PickupActivity) as the edge reports it.
#include "edge_agent/core/command_unit.hpp"

#include <gtest/gtest.h>

#include "tests/edge_agent/core/harness.hpp"

namespace fogbot::edge {
namespace {

using test::drive;

constexpr int64_t kTick = 5000;

int count(const TickOutput& out, EdgeEvent kind) {
  int n = 0;
  for (std::size_t i = 0; i < out.event_count; ++i) n += out.events[i].kind == kind ? 1 : 0;
  return n;
}

TEST(CommandUnitRequests, AnArmRequestActsOnceAndRidesOnEveryTick) {
  CommandUnit unit{EdgeConfig{}};
  EXPECT_TRUE(unit.on_arm(ArmRequest::grasp, 100));
  EXPECT_FALSE(unit.on_arm(ArmRequest::grasp, 100));  // a copy
  // The balancer sees grasp with seq 1 on every tick until the next request; seq 1 starts it once.
  for (int64_t t = 0; t < 3 * kTick; t += kTick) {
    const TickOutput out = unit.tick(t);
    EXPECT_EQ(out.arm.request, ArmRequest::grasp);
    EXPECT_EQ(out.arm.seq, 1U);
  }
}

TEST(CommandUnitRequests, TheEstopDropsAPendingArmRequestAndRefusesNewOnesUntilReleased) {
  CommandUnit unit{EdgeConfig{}};
  ASSERT_TRUE(unit.on_arm(ArmRequest::clap, 1));
  unit.on_estop(0);
  TickOutput out = unit.tick(0);
  EXPECT_EQ(out.arm.request, ArmRequest::none);
  EXPECT_FALSE(unit.on_arm(ArmRequest::disco, 2));
  out = unit.tick(kTick);
  EXPECT_EQ(out.arm.request, ArmRequest::none);
  EXPECT_EQ(out.arm.seq, 1U);  // nothing new to start
  unit.on_estop_release(2 * kTick);
  // Request 2 was refused, not remembered: its repeat after the release acts (seq 1 -> 2).
  EXPECT_TRUE(unit.on_arm(ArmRequest::disco, 2));
  out = unit.tick(3 * kTick);
  EXPECT_EQ(out.arm.request, ArmRequest::disco);
  EXPECT_EQ(out.arm.seq, 2U);
}

TEST(CommandUnitRequests, CopiesOfOneStartRequestActOnceAndFenceOnlyAtTheFirst) {
  CommandUnit unit{EdgeConfig{}};
  const int64_t first = 1'000'000;
  unit.on_mode(ModeRequest::start_pickup, 7, first, first);
  EXPECT_TRUE(unit.pickup_activity().active);
  EXPECT_EQ(unit.pickup_activity().starts, 1U);
  EXPECT_EQ(unit.pickup_activity().first_start_us, first);
  TickOutput out = unit.tick(first);
  EXPECT_EQ(count(out, EdgeEvent::pickup_started), 1);
  EXPECT_TRUE(out.pickup_active);
  // A copy at 2 s: no second start, and no fence at 2 s (a command sent at 1.5 s still counts).
  unit.on_mode(ModeRequest::start_pickup, 7, 2'000'000, 2'000'000);
  EXPECT_EQ(unit.pickup_activity().starts, 1U);
  EXPECT_EQ(unit.on_drive(drive(Source::pickup, 1, 1'500'000, 0.2F), 2'000'000), DriveVerdict::accepted);
  out = unit.tick(2'000'000);
  EXPECT_EQ(count(out, EdgeEvent::pickup_started), 0);
  // A command sent before the first copy (0.9 s, within its 2 s TTL) is fenced.
  EXPECT_EQ(unit.on_drive(drive(Source::pickup, 2, 900'000, 0.2F, true, 2000), 2'000'000), DriveVerdict::fenced);
}

TEST(CommandUnitRequests, CancelAndTeleopModeEndThePickupAndANewStartLiftsTheCancel) {
  for (const ModeRequest end : {ModeRequest::cancel_pickup, ModeRequest::teleop}) {
    CommandUnit unit{EdgeConfig{}};
    unit.on_mode(ModeRequest::start_pickup, 1, 0, 0);
    unit.tick(0);
    unit.on_mode(end, 2, kTick, kTick);
    unit.on_mode(end, 2, kTick, kTick);  // every copy acts; the cancel is raised once
    EXPECT_FALSE(unit.pickup_activity().active);
    EXPECT_TRUE(unit.pickup_cancelled());
    TickOutput out = unit.tick(kTick);
    EXPECT_EQ(count(out, EdgeEvent::pickup_cancelled), 1);
    EXPECT_FALSE(out.pickup_active);
    // A new request starts a second pickup; the first start's time stays.
    unit.on_mode(ModeRequest::start_pickup, 3, 2 * kTick, 2 * kTick);
    EXPECT_FALSE(unit.pickup_cancelled());
    EXPECT_TRUE(unit.pickup_activity().active);
    EXPECT_EQ(unit.pickup_activity().starts, 2U);
    EXPECT_EQ(unit.pickup_activity().first_start_us, 0);
  }
}

TEST(CommandUnitRequests, APickupCommandStartsThePickupWhenEveryRequestCopyWasLost) {
  CommandUnit unit{EdgeConfig{}};
  EXPECT_FALSE(unit.pickup_activity().active);
  EXPECT_FALSE(unit.pickup_activity().first_start_us.has_value());
  ASSERT_EQ(unit.on_drive(drive(Source::pickup, 1, 400'000, 0.2F), 410'000), DriveVerdict::accepted);
  EXPECT_TRUE(unit.pickup_activity().active);
  EXPECT_EQ(unit.pickup_activity().first_start_us, 410'000);
  // Further commands of the same pickup start nothing more.
  ASSERT_EQ(unit.on_drive(drive(Source::pickup, 2, 650'000, 0.2F), 660'000), DriveVerdict::accepted);
  EXPECT_EQ(unit.pickup_activity().starts, 1U);
}

TEST(CommandUnitRequests, CommandsInFlightAfterACancelDoNotRestartThePickup) {
  CommandUnit unit{EdgeConfig{}};
  ASSERT_EQ(unit.on_drive(drive(Source::pickup, 1, 0, 0.2F), 1000), DriveVerdict::accepted);
  unit.cancel_pickup(2000);
  // The server's next command was already on its way: accepted by the channel, but no new start.
  EXPECT_EQ(unit.on_drive(drive(Source::pickup, 2, 1500, 0.2F), 250'000), DriveVerdict::accepted);
  EXPECT_FALSE(unit.pickup_activity().active);
  EXPECT_EQ(unit.pickup_activity().starts, 1U);
}

TEST(CommandUnitRequests, TheOperatorTakingOverEndsThePickup) {
  CommandUnit unit{EdgeConfig{}};
  int64_t now = 0;
  ASSERT_EQ(unit.on_drive(drive(Source::pickup, 1, now, 0.2F), now), DriveVerdict::accepted);
  unit.tick(now);
  ASSERT_TRUE(unit.pickup_activity().active);
  // Operator motion input while the pickup runs: the mux cancels the pickup at the next tick.
  now += kTick;
  ASSERT_EQ(unit.on_drive(drive(Source::teleop, 1, now, -0.3F), now), DriveVerdict::accepted);
  const TickOutput out = unit.tick(now);
  EXPECT_EQ(count(out, EdgeEvent::pickup_cancelled_by_operator), 1);
  EXPECT_FALSE(out.pickup_active);
  EXPECT_FALSE(unit.pickup_activity().active);
}

}  // namespace
}  // namespace fogbot::edge
