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

TEST(ApplyOwnAction, AStartRunsTheOutcomeAndACancelEndsOnlyARunningOne) {
  RobotStatus status;
  apply_own_action({CommandKind::pickup_cancel}, status);
  EXPECT_EQ(status.pickup, PickupOutcome::none);  // nothing ran: nothing cancelled
  apply_own_action({CommandKind::pickup_start}, status);
  EXPECT_EQ(status.pickup, PickupOutcome::running);
  apply_own_action({CommandKind::pickup_cancel}, status);
  EXPECT_EQ(status.pickup, PickupOutcome::cancelled);
  status.pickup = PickupOutcome::succeeded;
  apply_own_action({CommandKind::pickup_cancel}, status);
  EXPECT_EQ(status.pickup, PickupOutcome::succeeded);  // a finished pickup keeps its result
  apply_own_action({CommandKind::stop}, status);
  EXPECT_EQ(status.pickup, PickupOutcome::succeeded);
}

}  // namespace
}  // namespace fogbot::console
