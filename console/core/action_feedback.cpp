#include "console/core/action_feedback.hpp"

#include "console/core/pickup_tracking.hpp"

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

void apply_own_action(const PlayerAction& action, std::optional<std::uint64_t> pickup_id, RobotStatus& status) {
  if (action.kind == CommandKind::pickup_start && pickup_id) on_start_sent(*pickup_id, status);
  if (action.kind == CommandKind::pickup_cancel) on_cancel_sent(status);
}

}  // namespace fogbot::console
