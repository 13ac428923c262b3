#pragma once
// The session's MCAP file (--record): opens it, writes each channel message it is given (stamped
// with the wall clock: MCAP's log time), and closes it valid. Without a path it takes nothing, so
// that nobody builds records for it.
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>

#include "console/core/recording.hpp"
#include "console/core/session_sink.hpp"

namespace fogbot::console {

class RecordingFile final : public SessionSink {
 public:
  /// An empty path records nothing. Throws std::runtime_error when the file cannot be written;
  /// at max_bytes the recording stops taking messages (counted as dropped).
  RecordingFile(const std::string& path, std::uint64_t max_bytes);
  ~RecordingFile() override;
  RecordingFile(const RecordingFile&) = delete;
  RecordingFile& operator=(const RecordingFile&) = delete;

  /// Every channel while the file is open.
  [[nodiscard]] bool takes(SessionChannel channel) const override;
  void take(SessionChannel channel, std::uint64_t time_ns, const std::shared_ptr<const std::string>& json) override;
  /// Writes the closing records and closes the file; later messages are not taken.
  void close();

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] std::uint64_t messages() const;
  [[nodiscard]] std::uint64_t dropped() const;

 private:
  std::string path_;
  std::ofstream file_;
  std::unique_ptr<SessionRecorder> recorder_;
  std::uint64_t messages_ = 0;  // as of close()
  std::uint64_t dropped_ = 0;
};

}  // namespace fogbot::console
