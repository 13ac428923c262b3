#pragma once
// What the console shows for an operator action as it sends it, before the robot answers: the line
// for the event list, and the pickup outcome the action implies at once (the server's pickup phases
// and events correct it as they arrive, e.g. a cancel lost while the pickup still runs).
#include <optional>
#include <string>

#include "console/core/robot_status.hpp"
#include "console/core/script.hpp"

namespace fogbot::console {

/// "stop sent", "E-STOP latched (sending)", "arm clap", ...; nullopt for a drive (sent every tick).
std::optional<std::string> action_event(const PlayerAction& action);

/// A pickup start makes the outcome running; a cancel makes a running pickup cancelled.
void apply_own_action(const PlayerAction& action, RobotStatus& status);

}  // namespace fogbot::console
