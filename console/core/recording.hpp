#pragma once
// A console session as MCAP: JSON-encoded channels with JSON Schemas, so that Foxglove shows the
// operator's commands, telemetry, detections, pickup status, events and the camera (as
// foxglove.CompressedImage, JPEG bytes base64 in "data").
#include <cstdint>
#include <ostream>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "console/core/commands.hpp"
#include "console/core/mcap_writer.hpp"

namespace fogbot::console {

enum class RecordChannel : std::uint8_t { command, telemetry, detections, pickup, event, camera };

class SessionRecorder {
 public:
  /// Stops taking messages once the file holds max_bytes (they are counted as dropped); the file
  /// stays valid, since finish() still writes DataEnd, Footer and magic.
  SessionRecorder(std::ostream& out, std::string library = "fogbot-console",
                  std::uint64_t max_bytes = 1ULL << 30);

  /// Records one JSON message on a channel at a wall-clock time in nanoseconds since the epoch.
  McapResult record(RecordChannel channel, std::uint64_t time_ns, const nlohmann::json& message);
  /// Records a command as sent (one record per copy).
  McapResult record_command(std::uint64_t time_ns, const Command& command);
  /// Records one camera frame as foxglove.CompressedImage.
  McapResult record_jpeg(std::uint64_t time_ns, std::span<const std::uint8_t> jpeg,
                         const std::string& frame_id = "camera");
  McapResult finish() { return writer_.finish(); }
  [[nodiscard]] std::uint64_t messages() const { return writer_.messages(); }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }
  [[nodiscard]] std::uint64_t bytes() const { return writer_.bytes_written(); }

  /// The topic of a channel ("/console/command", ...).
  static const char* topic(RecordChannel channel);

 private:
  McapWriter writer_;
  std::uint64_t max_bytes_;
  std::uint64_t dropped_ = 0;
  std::uint16_t channel_ids_[6] = {};
};

/// The JSON form of a command (also what the recorder writes).
nlohmann::json to_json(const Command& command);

}  // namespace fogbot::console
