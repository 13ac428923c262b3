#pragma once
// What the console shows for an operator action as it sends it, before the robot answers: the line
// for the event list, and the pickup outcome the action implies at once (the server's pickup phases
// and events correct it as they arrive, e.g. a cancel lost while the pickup still runs).
#include <cstdint>
#include <optional>
#include <string>

#include "console/core/robot_status.hpp"
#include "console/core/script.hpp"

namespace fogbot::console {

/// "stop sent", "E-STOP latched (sending)", "arm clap", ...; nullopt for a drive (sent every tick).
std::optional<std::string> action_event(const PlayerAction& action);

/// A pickup start makes the outcome pending on that start's request id (`pickup_id`: nullopt when
/// the sender dropped the start, which then changes nothing); a cancel makes a pending or running
/// pickup cancelled (console/core/pickup_tracking.hpp).
void apply_own_action(const PlayerAction& action, std::optional<std::uint64_t> pickup_id, RobotStatus& status);

}  // namespace fogbot::console
