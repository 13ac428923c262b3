#include <gtest/gtest.h>

#include "console/protocol_mapping.hpp"

#include "console/core/action_feedback.hpp"

namespace fogbot::console {
namespace {

Command make(CommandKind kind, std::uint64_t id = 0, std::uint8_t copy = 0) {
  Command c;
  c.kind = kind;
  c.command_id = id;
  c.copy = copy;
  return c;
}

TEST(CommandEncoder, DrivesTakeFreshSeqsAndStopCopiesShareOne) {
  // First seq 1000: drives 1000, 1001; the stop (3 copies) 1002; the next drive 1003.
  CommandEncoder encoder(1000, 500);
  Command drive = make(CommandKind::drive);
  drive.drive.linear_mps = 0.25;
  const auto d0 = std::get<protocol::Drive>(encoder.encode(drive, 10));
  const auto d1 = std::get<protocol::Drive>(encoder.encode(drive, 20));
  EXPECT_EQ(d0.origin_seq, 1000U);
  EXPECT_EQ(d1.origin_seq, 1001U);
  EXPECT_TRUE(d0.deadman);
  EXPECT_EQ(d0.ttl_ms, 500);
  EXPECT_FLOAT_EQ(d0.linear_mps, 0.25f);
  EXPECT_EQ(d1.origin_time_us, 20);
  for (std::uint8_t copy = 0; copy < 3; ++copy) {
    const auto stop = std::get<protocol::Stop>(encoder.encode(make(CommandKind::stop, 7, copy), 30));
    EXPECT_EQ(stop.origin_seq, 1002U);
    EXPECT_EQ(stop.copy, copy);
  }
  EXPECT_EQ(std::get<protocol::Drive>(encoder.encode(drive, 40)).origin_seq, 1003U);
  // A new stop action gets a new seq.
  EXPECT_EQ(std::get<protocol::Stop>(encoder.encode(make(CommandKind::stop, 8), 50)).origin_seq,
            1004U);
}

TEST(CommandEncoder, ActionsCarryTheirIdOffsetByTheStartSeq) {
  CommandEncoder encoder(1'000'000, 500);
  Command arm = make(CommandKind::arm, 3, 1);
  arm.arm = ArmAction::disco;
  const auto a = std::get<protocol::Arm>(encoder.encode(arm, 0));
  EXPECT_EQ(a.action, protocol::ArmActionKind::disco);
  EXPECT_EQ(a.origin_seq, 1'000'003U);
  Command pickup = make(CommandKind::pickup_start, 4);
  pickup.tag_id = 9;
  const auto m = std::get<protocol::Mode>(encoder.encode(pickup, 0));
  EXPECT_EQ(m.mode, protocol::ModeKind::start_pickup);
  EXPECT_EQ(m.tag_id, 9);
  EXPECT_EQ(std::get<protocol::Mode>(encoder.encode(make(CommandKind::pickup_cancel, 5), 0)).mode,
            protocol::ModeKind::cancel_pickup);
  EXPECT_EQ(std::get<protocol::EStop>(encoder.encode(make(CommandKind::estop, 0, 4), 9)).copy, 4);
  EXPECT_TRUE(std::holds_alternative<protocol::EStopRelease>(
      encoder.encode(make(CommandKind::estop_release), 0)));
}

TEST(ApplyTelemetry, FillsStatusAndLink) {
  protocol::Telemetry t;
  t.liveness_state = protocol::LivenessState::ramping_down;
  t.estopped = true;
  t.linear_mps = 0.2f;
  t.teleop.window_ms = 180;
  t.rejected = 4;
  RobotStatus status;
  LinkView link;
  apply_telemetry(t, status, link);
  EXPECT_TRUE(status.telemetry_seen);
  EXPECT_EQ(status.liveness, "ramping_down");
  EXPECT_EQ(status.mode, "estop");
  EXPECT_DOUBLE_EQ(link.window_ms, 180);
  EXPECT_EQ(link.auth_rejects, 4U);
  t.estopped = false;
  t.pickup_active = true;
  apply_telemetry(t, status, link);
  EXPECT_EQ(status.mode, "pickup");
  EXPECT_EQ(status.pickup, PickupOutcome::running);
}

TEST(ApplyPickup, OutcomeFollowsPhaseAndEvents) {
  RobotStatus status;
  PickupView view;
  protocol::PickupStatus p;
  p.pickup_id = 7;
  p.phase = protocol::PickupPhase::approach;
  EXPECT_TRUE(apply_pickup_status(p, status, view));
  EXPECT_EQ(status.pickup, PickupOutcome::running);
  EXPECT_EQ(status.pickup_id, 7u);
  EXPECT_TRUE(view.active);
  p.phase = protocol::PickupPhase::done;
  apply_pickup_status(p, status, view);
  EXPECT_EQ(status.pickup, PickupOutcome::succeeded);
  EXPECT_FALSE(view.active);
  EXPECT_EQ(view.phase, "done");
  const auto line = apply_event({protocol::EventCode::pickup_cancelled_by_operator, "space"}, status);
  EXPECT_EQ(status.pickup, PickupOutcome::cancelled);
  EXPECT_EQ(line, "pickup cancelled by operator: space");
  apply_event({protocol::EventCode::robot_fell, ""}, status);
  EXPECT_TRUE(status.fell);
}

TEST(ApplyPickup, AfterAStartTheOldPickupsRepeatedOutcomeAndEventsAreNotTheNewOnes) {
  // Pickup 7 failed (an e-stop); the operator starts pickup 8. The server's repeated final status of
  // 7 and 7's failure event, still in flight, leave 8 pending and the view untouched; 8's first
  // status acknowledges it.
  RobotStatus status;
  PickupView view;
  protocol::PickupStatus old;
  old.pickup_id = 7;
  old.phase = protocol::PickupPhase::failed;
  old.reason = "e-stop";
  apply_pickup_status(old, status, view);
  ASSERT_EQ(status.pickup, PickupOutcome::failed);
  apply_own_action({CommandKind::pickup_start}, 8, status);
  EXPECT_EQ(status.pickup, PickupOutcome::pending);
  view.reason = "";
  EXPECT_FALSE(apply_pickup_status(old, status, view));
  apply_event({protocol::EventCode::pickup_failed, "pickup ended: e-stop"}, status);
  protocol::Telemetry t;
  t.pickup_active = true;  // the edge's flag, perhaps still 7's
  LinkView link;
  apply_telemetry(t, status, link);
  EXPECT_EQ(status.pickup, PickupOutcome::pending);
  EXPECT_EQ(view.reason, "");
  EXPECT_EQ(status.pickup_statuses_ignored, 1u);
  protocol::PickupStatus fresh;
  fresh.pickup_id = 8;
  fresh.phase = protocol::PickupPhase::approach;
  EXPECT_TRUE(apply_pickup_status(fresh, status, view));
  EXPECT_EQ(status.pickup, PickupOutcome::running);
  EXPECT_FALSE(apply_pickup_status(old, status, view));  // 7 stays superseded
  EXPECT_EQ(status.pickup, PickupOutcome::running);
  // The server ends 8 from outside without an outcome (a cancel): its idle status says so.
  fresh.phase = protocol::PickupPhase::idle;
  EXPECT_TRUE(apply_pickup_status(fresh, status, view));
  EXPECT_EQ(status.pickup, PickupOutcome::cancelled);
}

}  // namespace
}  // namespace fogbot::console
