#pragma once
// Which pickup the console's outcome (RobotStatus::pickup, which every script condition on the pickup
// reads) refers to. After the operator's start it refers to the new pickup, `pending` until the
// server's first status of it (its pickup_id is the start request's id) arrives: a final status of
// the pickup before, repeated by the server for a while, or its outcome event still in flight, is not
// taken for the new one. docs/console.md, "Which pickup the conditions mean".
// Pure: no wire types, no clock.
#include <cstdint>

#include "console/core/robot_status.hpp"

namespace fogbot::console {

/// What a server's pickup status says of its pickup.
enum class PickupReport : std::uint8_t { idle, running, succeeded, failed };

/// The operator sent a pickup start whose request id (the Mode's origin_seq) is pickup_id: the
/// outcome is pending on that pickup, and the pickup followed until now is superseded.
void on_start_sent(std::uint64_t pickup_id, RobotStatus& status);
/// The operator sent a cancel: a pending or running pickup is cancelled (a finished one keeps its
/// result).
void on_cancel_sent(RobotStatus& status);
/// A server status of pickup `pickup_id`. Ignored (false, counted in pickup_statuses_ignored) when
/// it is about another pickup than the pending one, or about the superseded one; otherwise the
/// outcome follows it (idle: the server ended it without an outcome, so a pending or running pickup
/// is cancelled) and the console follows that pickup.
bool on_pickup_status(std::uint64_t pickup_id, PickupReport report, RobotStatus& status);
/// An outcome the server or the robot announced by an event (running for "pickup started"). Events
/// name no pickup, so while a start is pending they are taken as the pickup before's (false).
bool on_pickup_event(PickupOutcome outcome, RobotStatus& status);
/// Telemetry's pickup flag: a pickup runs on the robot. It makes the outcome running only when the
/// console knew of none (another operator started it): after a start or a cancel, the flag of a
/// datagram still in flight may be the pickup before's, and the server's statuses say more.
void on_pickup_active(bool active, RobotStatus& status);

}  // namespace fogbot::console
