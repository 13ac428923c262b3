#pragma once
// Between the console core's types and the wire protocol: commands to messages, and what the
// robot and server report into the console's RobotStatus and view. No sockets here.
#include <cstdint>
#include <string>

#include "console/core/commands.hpp"
#include "console/core/robot_status.hpp"
#include "console/core/view.hpp"
#include "protocol/messages.hpp"

namespace fogbot::console {

/// Turns commands into messages. Teleop drives and stops share one strictly increasing origin_seq
/// stream (the edge's sequence tracker); copies of one stop share their seq, so the edge acts on
/// the first; arm and mode copies share the action's id, offset by the start's wall-clock time so
/// that a restarted console never repeats an id.
class CommandEncoder {
 public:
  CommandEncoder(std::uint64_t first_seq, std::uint16_t ttl_ms);
  protocol::Message encode(const Command& command, std::int64_t now_us);
  [[nodiscard]] std::uint64_t last_seq() const { return next_seq_ - 1; }
  /// The origin_seq the copies of action `command_id` (arm, pickup) carry: a pickup start's is the
  /// pickup_id of the server's statuses of that pickup.
  [[nodiscard]] std::uint64_t action_seq(std::uint64_t command_id) const { return base_ + command_id; }

 private:
  std::uint64_t base_;
  std::uint64_t next_seq_;
  std::uint16_t ttl_ms_;
  std::uint64_t stop_command_id_ = 0;
  std::uint64_t stop_seq_ = 0;
};

const char* event_name(protocol::EventCode code);

void apply_telemetry(const protocol::Telemetry& telemetry, RobotStatus& status, LinkView& link);
/// Updates the pickup view and the outcome the scripts wait on; false (nothing updated, counted in
/// RobotStatus::pickup_statuses_ignored) for a status of another pickup than the one followed.
bool apply_pickup_status(const protocol::PickupStatus& pickup, RobotStatus& status,
                         PickupView& view);
/// Updates the outcome from an event; returns the line for the event list.
std::string apply_event(const protocol::Event& event, RobotStatus& status);

}  // namespace fogbot::console
