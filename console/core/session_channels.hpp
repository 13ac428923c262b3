#pragma once
// The channels of a console session, defined once: each channel's topic, schema name and JSON
// Schema. The MCAP recording (SessionRecorder) and the live Foxglove view (FoxgloveHub) both take
// their channels from this table, so that a recording replays in Foxglove as the session looked
// live. Every channel is JSON-encoded with a JSON Schema: Foxglove reads JSON messages of its own
// schemas (foxglove.CompressedImage with base64 data, foxglove.ImageAnnotations, ...) and plots the
// numbers of any other, and JSON needs no code generator and no new dependency.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace fogbot::console {

enum class SessionChannel : std::uint8_t {
  command,      // every command copy the console sends
  telemetry,    // the robot's telemetry
  link,         // the console's link statistics
  pose,         // the robot's odometry pose as foxglove.FrameTransform
  detections,   // the server's tag detections
  pickup,       // the automatic pickup's status
  log,          // robot and console events as foxglove.Log
  camera,       // the camera view as foxglove.CompressedImage
  annotations,  // the camera overlays (tag outline, target box, centre line) as foxglove.ImageAnnotations
};

inline constexpr std::size_t kSessionChannelCount = 9;
inline constexpr std::array<SessionChannel, kSessionChannelCount> kSessionChannels = {
    SessionChannel::command, SessionChannel::telemetry, SessionChannel::link,
    SessionChannel::pose,    SessionChannel::detections, SessionChannel::pickup,
    SessionChannel::log,     SessionChannel::camera,    SessionChannel::annotations};

/// The message and schema encodings of every channel.
inline constexpr const char* kChannelMessageEncoding = "json";
inline constexpr const char* kChannelSchemaEncoding = "jsonschema";

struct ChannelSpec {
  const char* topic;
  const char* schema_name;
  bool image;  // large and superseded by the next one: a live client that falls behind loses these first
};

/// The channel's row of the table.
const ChannelSpec& channel_spec(SessionChannel channel);
/// The channel's JSON Schema as text (built once).
const std::string& channel_schema(SessionChannel channel);
/// The channel's index in kSessionChannels (0-based).
inline std::size_t channel_index(SessionChannel channel) { return static_cast<std::size_t>(channel); }

}  // namespace fogbot::console
