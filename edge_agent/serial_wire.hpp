#pragma once
// The edge's values and the serial link's (firmware/fogbot_link/include/fogbot_link/messages.h),
// mapped case by case, as wire_mapping does for the UDP protocol. Pure.
#include <cstdint>

#include "edge_agent/balancer.hpp"
#include "fogbot_link/messages.h"

namespace fogbot::edge {

/// The command frame's content for one tick's set-point.
fogbot_link_command to_link_command(const BalancerSetpoint& setpoint);

/// The robot's report from a state frame (validated by fogbot_link_unpack_state) that arrived at now_us.
RobotReport robot_report_of(const fogbot_link_state& state, std::int64_t now_us);

/// FOGBOT_LINK_COMMAND_* as the report names it: "none", "fresh", "expired".
const char* command_state_name(std::uint8_t command_state);

}  // namespace fogbot::edge
