#pragma once
// A console session as MCAP: one channel per session channel (session_channels.hpp: the same topics,
// schema names and JSON Schemas the live Foxglove view advertises), each message the JSON record
// the caller built for it.
#include <array>
#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>

#include "console/core/mcap_writer.hpp"
#include "console/core/session_channels.hpp"

namespace fogbot::console {

class SessionRecorder {
 public:
  /// Writes the header, then a Schema and a Channel record for every session channel. Stops taking
  /// messages once the file holds max_bytes (they are counted as dropped); the file stays valid,
  /// since finish() still writes DataEnd, Footer and magic.
  SessionRecorder(std::ostream& out, std::string library = "fogbot-console",
                  std::uint64_t max_bytes = 1ULL << 30);

  /// Records one JSON message on a channel at a wall-clock time in nanoseconds since the epoch.
  McapResult record(SessionChannel channel, std::uint64_t time_ns, std::string_view json);
  McapResult finish() { return writer_.finish(); }
  [[nodiscard]] std::uint64_t messages() const { return writer_.messages(); }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_; }
  [[nodiscard]] std::uint64_t bytes() const { return writer_.bytes_written(); }

 private:
  McapWriter writer_;
  std::uint64_t max_bytes_;
  std::uint64_t dropped_ = 0;
  std::array<std::uint16_t, kSessionChannelCount> channel_ids_{};
};

}  // namespace fogbot::console
