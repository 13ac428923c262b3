#include "console/core/action_feedback.hpp"

namespace fogbot::console {

std::optional<std::string> action_event(const PlayerAction& action) {
  switch (action.kind) {
    case CommandKind::stop: return "stop sent";
    case CommandKind::estop: return "E-STOP latched (sending)";
    case CommandKind::estop_release: return "e-stop release sent";
    case CommandKind::arm: return std::string("arm ") + to_string(action.arm);
    case CommandKind::pickup_start: return "pickup start sent";
    case CommandKind::pickup_cancel: return "pickup cancel sent";
    case CommandKind::drive: return std::nullopt;
  }
  return std::nullopt;
}

void apply_own_action(const PlayerAction& action, RobotStatus& status) {
  if (action.kind == CommandKind::pickup_start) status.pickup = PickupOutcome::running;
  if (action.kind == CommandKind::pickup_cancel && status.pickup == PickupOutcome::running) {
    status.pickup = PickupOutcome::cancelled;
  }
}

}  // namespace fogbot::console
