#pragma once
// The edge core's enumerations and the wire's (protocol/messages.hpp), mapped case by case in both
// directions, so that a value added on one side fails to compile here (-Wswitch) instead of being
// misread on the other. Pure.
#include <optional>

#include "edge_agent/core/types.hpp"
#include "protocol/messages.hpp"

namespace fogbot::edge {

/// The command source a drive or stop message speaks for.
Source source_of(protocol::CommandSource source);
/// The source as telemetry names it.
protocol::CommandSource to_wire(Source source);
/// The command unit's state as telemetry names it.
protocol::LivenessState to_wire(LivenessState state);
/// The request of an arm message.
ArmRequest arm_request_of(protocol::ArmActionKind action);
/// The request as the balancer link carries it (none: no action).
std::optional<protocol::ArmActionKind> to_wire(ArmRequest request);
/// The request of a mode message.
ModeRequest mode_request_of(protocol::ModeKind mode);
/// The event code under which an edge event is sent to the server (and relayed to operators);
/// none for the events that stay in the edge's log.
std::optional<protocol::EventCode> event_code_of(EdgeEvent event);

}  // namespace fogbot::edge
