#pragma once
// The edge's 20 Hz telemetry message, made from what one tick decided, what the robot reported and
// the command unit's link statistics. Pure: the node gathers the inputs and sends the result.
#include <cstdint>
#include <optional>

#include "edge_agent/core/types.hpp"
#include "edge_agent/robot_report.hpp"
#include "protocol/messages.hpp"

namespace fogbot::edge {

/// What the command unit and the receiver know beyond one tick's output.
struct TelemetryFacts {
  std::int64_t now_us = 0;  ///< becomes robot_time_us
  bool estop_latched = false;
  SourceStatus teleop;
  SourceStatus pickup;
  std::uint64_t rejected = 0;  ///< datagrams the edge's receiver rejected, every reason
  bool camera_stopped = false;  ///< the robot's own camera (--camera) stopped delivering
};

/// The telemetry message. Without a robot report (the low-level controller has not been heard yet)
/// the robot's fields keep their zero values. Counters beyond the wire's 32 bits are sent as its
/// largest value.
protocol::Telemetry to_telemetry(const TickOutput& out, const std::optional<RobotReport>& robot,
                                 const TelemetryFacts& facts);

/// One source's link statistics as telemetry carries them.
protocol::SourceLink to_source_link(const SourceStatus& status);

}  // namespace fogbot::edge
