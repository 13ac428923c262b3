#include "console/core/pickup_tracking.hpp"

namespace fogbot::console {

void on_start_sent(std::uint64_t pickup_id, RobotStatus& status) {
  if (status.pickup_id != pickup_id) status.superseded_pickup_id = status.pickup_id;
  status.pickup_id = pickup_id;
  status.pickup = PickupOutcome::pending;
}

void on_cancel_sent(RobotStatus& status) {
  if (status.pickup == PickupOutcome::running || status.pickup == PickupOutcome::pending) {
    status.pickup = PickupOutcome::cancelled;
  }
}

bool on_pickup_status(std::uint64_t pickup_id, PickupReport report, RobotStatus& status) {
  const bool waiting = status.pickup == PickupOutcome::pending;
  // 0 is "no pickup started": never the one a start waits for, and never a superseded one.
  const bool superseded = pickup_id != 0 && pickup_id == status.superseded_pickup_id;
  if ((waiting && pickup_id != status.pickup_id) || superseded) {
    ++status.pickup_statuses_ignored;
    return false;
  }
  // Not waiting: another operator's newer pickup of the same robot is followed too.
  status.pickup_id = pickup_id;
  switch (report) {
    case PickupReport::idle:
      // The server ended this pickup without an outcome (a cancel): a finished one keeps its result.
      if (waiting || status.pickup == PickupOutcome::running) status.pickup = PickupOutcome::cancelled;
      break;
    case PickupReport::running: status.pickup = PickupOutcome::running; break;
    case PickupReport::succeeded: status.pickup = PickupOutcome::succeeded; break;
    case PickupReport::failed: status.pickup = PickupOutcome::failed; break;
  }
  return true;
}

bool on_pickup_event(PickupOutcome outcome, RobotStatus& status) {
  if (status.pickup == PickupOutcome::pending) return false;
  status.pickup = outcome;
  return true;
}

void on_pickup_active(bool active, RobotStatus& status) {
  if (active && status.pickup == PickupOutcome::none) status.pickup = PickupOutcome::running;
}

}  // namespace fogbot::console
