#pragma once
// The session's MCAP file (--record): opens it, writes each message the console receives or sends
// as its JSON record stamped with the wall clock (MCAP's log time), and closes it valid. Without a
// path every call is accepted and nothing is written, so the caller need not ask.
#include <cstdint>
#include <fstream>
#include <memory>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "console/core/commands.hpp"
#include "console/core/recording.hpp"
#include "protocol/messages.hpp"

namespace fogbot::console {

/// The JSON records of the server's messages, as the recording's channels hold them.
nlohmann::json telemetry_record(const protocol::Telemetry& telemetry);
nlohmann::json pickup_record(const protocol::PickupStatus& pickup);
nlohmann::json detections_record(const protocol::Detections& detections);
nlohmann::json event_record(const protocol::Event& event);

class RecordingFile {
 public:
  /// An empty path records nothing. Throws std::runtime_error when the file cannot be written;
  /// at max_bytes the recording stops taking messages (counted as dropped).
  RecordingFile(const std::string& path, std::uint64_t max_bytes);
  ~RecordingFile();
  RecordingFile(const RecordingFile&) = delete;
  RecordingFile& operator=(const RecordingFile&) = delete;

  void telemetry(const protocol::Telemetry& telemetry);
  void pickup(const protocol::PickupStatus& pickup);
  void detections(const protocol::Detections& detections);
  void robot_event(const protocol::Event& event);
  /// One of the console's own event lines (code "console").
  void console_event(const std::string& text);
  /// One command copy as sent.
  void command(const Command& command);
  /// One completed camera frame.
  void camera(std::span<const std::uint8_t> jpeg);
  /// Writes the closing records and closes the file; later calls record nothing.
  void close();

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::uint64_t messages() const;
  [[nodiscard]] std::uint64_t dropped() const;

 private:
  void record(RecordChannel channel, const nlohmann::json& message);

  std::string path_;
  std::ofstream file_;
  std::unique_ptr<SessionRecorder> recorder_;
  std::uint64_t messages_ = 0;  // as of close()
  std::uint64_t dropped_ = 0;
};

}  // namespace fogbot::console
