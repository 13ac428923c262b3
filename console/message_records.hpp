#pragma once
// The JSON records of the server's messages on the session channels (session_channels.hpp), as
// the recording and the live Foxglove view carry them; the wire types' names are spelled out
// (liveness "active", phase "approach"), numbers keep their units in their names.
#include <cstdint>

#include <nlohmann/json.hpp>

#include "console/core/session_records.hpp"
#include "protocol/messages.hpp"

namespace fogbot::console {

/// /robot/telemetry: every field of the robot's telemetry.
nlohmann::json telemetry_record(const protocol::Telemetry& telemetry);
/// /robot/pose: the odometry pose as foxglove.FrameTransform from "odom" to "base_link".
nlohmann::json pose_record(const protocol::Telemetry& telemetry, std::uint64_t time_ns);
nlohmann::json pickup_record(const protocol::PickupStatus& pickup);
nlohmann::json detections_record(const protocol::Detections& detections);
/// /robot/log: a robot event as foxglove.Log (name "robot"), its level by what it means.
nlohmann::json event_record(const protocol::Event& event, std::uint64_t time_ns);
/// The Log level of a robot event: a fall is an error; e-stops, lost links, expired windows and
/// sessions and failed pickups are warnings; the rest is information.
LogLevel event_level(protocol::EventCode code);

}  // namespace fogbot::console
