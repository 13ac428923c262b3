#include <gtest/gtest.h>

#include "console/core/pickup_tracking.hpp"
#include "console/core/script.hpp"

namespace fogbot::console {
namespace {

TEST(PickupTracking, AStartIsPendingUntilAStatusOfItArrives) {
  RobotStatus status;
  on_pickup_status(7, PickupReport::failed, status);  // pickup 7 failed (say, an e-stop)
  ASSERT_EQ(status.pickup, PickupOutcome::failed);
  on_start_sent(8, status);
  EXPECT_EQ(status.pickup, PickupOutcome::pending);
  EXPECT_EQ(status.pickup_id, 8u);
  EXPECT_EQ(status.superseded_pickup_id, 7u);
  // 7's repeated outcome, a status naming no pickup and another operator's pickup 9 are not 8's.
  EXPECT_FALSE(on_pickup_status(7, PickupReport::failed, status));
  EXPECT_FALSE(on_pickup_status(0, PickupReport::succeeded, status));
  EXPECT_FALSE(on_pickup_status(9, PickupReport::running, status));
  EXPECT_EQ(status.pickup, PickupOutcome::pending);
  EXPECT_EQ(status.pickup_statuses_ignored, 3u);
  EXPECT_TRUE(on_pickup_status(8, PickupReport::running, status));
  EXPECT_EQ(status.pickup, PickupOutcome::running);
  // Once 8 is acknowledged, 7 stays superseded (a datagram reordered behind 8's), ...
  EXPECT_FALSE(on_pickup_status(7, PickupReport::succeeded, status));
  EXPECT_EQ(status.pickup, PickupOutcome::running);
  // ... while a newer pickup of the same robot (another operator's start) is followed.
  EXPECT_TRUE(on_pickup_status(9, PickupReport::running, status));
  EXPECT_EQ(status.pickup_id, 9u);
  EXPECT_TRUE(on_pickup_status(9, PickupReport::succeeded, status));
  EXPECT_EQ(status.pickup, PickupOutcome::succeeded);
}

TEST(PickupTracking, EventsNameNoPickupSoThoseArrivingWhilePendingAreThePickupBefores) {
  RobotStatus status;
  on_start_sent(8, status);
  EXPECT_FALSE(on_pickup_event(PickupOutcome::failed, status));
  EXPECT_FALSE(on_pickup_event(PickupOutcome::running, status));  // "pickup started": maybe 7's
  EXPECT_EQ(status.pickup, PickupOutcome::pending);
  on_pickup_status(8, PickupReport::running, status);
  EXPECT_TRUE(on_pickup_event(PickupOutcome::failed, status));
  EXPECT_EQ(status.pickup, PickupOutcome::failed);
}

TEST(PickupTracking, AnIdleStatusEndsAnUnfinishedPickupAsCancelledAndKeepsAFinishedResult) {
  RobotStatus status;
  on_start_sent(8, status);
  EXPECT_TRUE(on_pickup_status(8, PickupReport::idle, status));  // ended before it ran a step
  EXPECT_EQ(status.pickup, PickupOutcome::cancelled);
  on_start_sent(9, status);
  on_pickup_status(9, PickupReport::running, status);
  on_pickup_status(9, PickupReport::idle, status);
  EXPECT_EQ(status.pickup, PickupOutcome::cancelled);
  on_start_sent(10, status);
  on_pickup_status(10, PickupReport::succeeded, status);
  on_pickup_status(10, PickupReport::idle, status);
  EXPECT_EQ(status.pickup, PickupOutcome::succeeded);
}

TEST(PickupTracking, ACancelEndsAPendingOrRunningPickupOnly) {
  RobotStatus status;
  on_cancel_sent(status);
  EXPECT_EQ(status.pickup, PickupOutcome::none);
  on_start_sent(8, status);
  on_cancel_sent(status);
  EXPECT_EQ(status.pickup, PickupOutcome::cancelled);
  EXPECT_EQ(status.pickup_id, 8u);
  status.pickup = PickupOutcome::failed;
  on_cancel_sent(status);
  EXPECT_EQ(status.pickup, PickupOutcome::failed);
}

TEST(PickupTracking, TelemetrysPickupFlagOnlyRevealsAPickupTheConsoleKnewNothingOf) {
  RobotStatus status;
  on_pickup_active(false, status);
  EXPECT_EQ(status.pickup, PickupOutcome::none);
  on_pickup_active(true, status);  // another operator's pickup
  EXPECT_EQ(status.pickup, PickupOutcome::running);
  for (const PickupOutcome outcome : {PickupOutcome::pending, PickupOutcome::cancelled, PickupOutcome::failed,
                                      PickupOutcome::succeeded}) {
    status.pickup = outcome;
    on_pickup_active(true, status);  // perhaps a datagram from before the start or the cancel
    EXPECT_EQ(status.pickup, outcome) << to_string(outcome);
  }
}

TEST(PickupTracking, NoPickupConditionHoldsWhilePendingNegatedOrNot) {
  RobotStatus status;
  on_start_sent(8, status);
  for (const ConditionKind kind : {ConditionKind::pickup_done, ConditionKind::pickup_succeeded,
                                   ConditionKind::pickup_failed, ConditionKind::pickup_running}) {
    Condition c;
    c.kind = kind;
    EXPECT_FALSE(evaluate(c, status));
    EXPECT_FALSE(cannot_hold(c, status));
    c.negated = true;
    EXPECT_FALSE(evaluate(c, status));
  }
  Condition other;
  other.kind = ConditionKind::fell;
  other.negated = true;
  EXPECT_TRUE(evaluate(other, status));  // other conditions are not held up
}

}  // namespace
}  // namespace fogbot::console
