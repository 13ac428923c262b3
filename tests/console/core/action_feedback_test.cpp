#include <gtest/gtest.h>

#include "console/core/action_feedback.hpp"

namespace fogbot::console {
namespace {

TEST(ActionEvent, NamesEveryActionButDrive) {
  EXPECT_EQ(action_event({CommandKind::stop}), "stop sent");
  EXPECT_EQ(action_event({CommandKind::estop}), "E-STOP latched (sending)");
  EXPECT_EQ(action_event({CommandKind::estop_release}), "e-stop release sent");
  EXPECT_EQ(action_event({CommandKind::arm, ArmAction::disco}), "arm disco");
  EXPECT_EQ(action_event({CommandKind::pickup_start}), "pickup start sent");
  EXPECT_EQ(action_event({CommandKind::pickup_cancel}), "pickup cancel sent");
  EXPECT_FALSE(action_event({CommandKind::drive}));
}

TEST(ApplyOwnAction, AStartMakesItsPickupPendingAndACancelEndsOnlyAnUnfinishedOne) {
  RobotStatus status;
  apply_own_action({CommandKind::pickup_cancel}, std::nullopt, status);
  EXPECT_EQ(status.pickup, PickupOutcome::none);  // nothing ran: nothing cancelled
  apply_own_action({CommandKind::pickup_start}, 1005, status);
  EXPECT_EQ(status.pickup, PickupOutcome::pending);
  EXPECT_EQ(status.pickup_id, 1005u);
  apply_own_action({CommandKind::pickup_cancel}, 1006, status);
  EXPECT_EQ(status.pickup, PickupOutcome::cancelled);
  EXPECT_EQ(status.pickup_id, 1005u);  // a cancel is no new pickup
  status.pickup = PickupOutcome::succeeded;
  apply_own_action({CommandKind::pickup_cancel}, 1007, status);
  EXPECT_EQ(status.pickup, PickupOutcome::succeeded);  // a finished pickup keeps its result
  apply_own_action({CommandKind::stop}, 1008, status);
  EXPECT_EQ(status.pickup, PickupOutcome::succeeded);
  // A start the sender dropped (queue full: no id) was never sent and changes nothing.
  apply_own_action({CommandKind::pickup_start}, std::nullopt, status);
  EXPECT_EQ(status.pickup, PickupOutcome::succeeded);
}

}  // namespace
}  // namespace fogbot::console
