#pragma once
// The four scenarios fogbot-scenario runs (docs/scenario.md), by name.

#include <string_view>

namespace fogbot::scenario {

/// What a trial does: a pickup of a box at rest or carried by a walking person, a teleop course, or
/// the fault timeline over a drive loop.
enum class Kind { static_pickup, carrier_pickup, teleop, faults };

/// "static", "carrier", "teleop", "faults".
std::string_view to_string(Kind kind);

/// The inverse of to_string; throws std::invalid_argument naming the known scenarios.
Kind parse_kind(std::string_view text);

/// The trial time-out of a scenario at --time-scale 1, in seconds.
double default_timeout_s(Kind kind);

}  // namespace fogbot::scenario
