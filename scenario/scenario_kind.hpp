#pragma once
// The scenarios fogbot-scenario runs (docs/scenario.md), by name, and the failover scenario's
// variants.

#include <string_view>

namespace fogbot::scenario {

/// What a trial does: a pickup of a box at rest (the robot facing it, turned away so that the tag
/// is out of view at the start, or anywhere: 0.6 to 5 m away, any heading) or carried by a walking person, a teleop course, the fault timeline
/// over a drive loop, or a relay fleet losing the robot's node (docs/fleet.md).
enum class Kind { static_pickup, turned_pickup, anywhere_pickup, carrier_pickup, teleop, faults, failover };

/// "static", "turned", "anywhere", "carrier", "teleop", "faults", "failover".
std::string_view to_string(Kind kind);

/// The inverse of to_string; throws std::invalid_argument naming the known scenarios.
Kind parse_kind(std::string_view text);

/// The trial time-out of a scenario at --time-scale 1, in seconds.
double default_timeout_s(Kind kind);

/// What the failover scenario does to the robot's relay node: kill -9 while the operator drives,
/// kill -9 during a pickup's phase 1 or 2, or cut the robot's hop to it (the node stays alive).
enum class FailoverVariant { drive, pickup, partition };
inline constexpr FailoverVariant kFailoverVariants[] = {FailoverVariant::drive, FailoverVariant::pickup,
                                                        FailoverVariant::partition};

/// "drive", "pickup", "partition".
std::string_view to_string(FailoverVariant variant);
/// The inverse of to_string; throws std::invalid_argument naming the variants.
FailoverVariant parse_failover_variant(std::string_view text);
/// The variant of trial `index` when the run does not fix one: drive, pickup, partition in turn.
FailoverVariant failover_variant_of_trial(int index);

}  // namespace fogbot::scenario
