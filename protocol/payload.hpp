#pragma once
// The payload layout of every message type (docs/protocol.md, "Messages"): what follows the header of
// a datagram, before its tag. Used by the datagram codec; pure, bounds-checked, no allocation beyond the
// messages' own strings.
#include "protocol/codec.hpp"
#include "protocol/wire.hpp"

namespace fogbot::protocol {

/// Telemetry::active_source on the wire when no source drives.
inline constexpr std::uint8_t kNoSource = 0xFF;

/// Whether a type byte names a message type.
constexpr bool known_message_type(std::uint8_t type) {
  return type >= static_cast<std::uint8_t>(MessageType::hello) &&
         type <= static_cast<std::uint8_t>(MessageType::camera_feedback);
}

/// Writes `message`'s payload; the writer's ok() turns false if it does not fit.
void write_payload(WireWriter& writer, const Message& message);

/// Reads a payload of `type` that must fill `reader` exactly. Reject::none, bad_length (too short or
/// too long for its type) or bad_value (a field outside its range), or unknown_type.
Reject read_payload(MessageType type, WireReader& reader, Message& out);

}  // namespace fogbot::protocol
