#pragma once
// Joystick input through the Linux joystick API: a /dev/input/jsN character device read without
// blocking, or a replay file of recorded js_event records paced by their own timestamps.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "console/core/joystick.hpp"

namespace fogbot::console {

class JoystickSource {
 public:
  /// Opens a device or a replay file; throws std::runtime_error naming the path.
  explicit JoystickSource(const std::string& path);
  ~JoystickSource();
  JoystickSource(const JoystickSource&) = delete;
  JoystickSource& operator=(const JoystickSource&) = delete;

  /// Events due at now_us (a device: whatever arrived; a replay: events whose time has come).
  std::vector<JsEvent> poll(std::int64_t now_us);
  [[nodiscard]] bool is_replay() const { return replay_; }
  [[nodiscard]] bool finished() const { return replay_ && next_ >= events_.size(); }
  [[nodiscard]] std::uint64_t read_errors() const { return read_errors_; }

 private:
  bool replay_ = false;
  int fd_ = -1;
  JsEventParser parser_;
  std::vector<JsEvent> events_;  // replay
  std::size_t next_ = 0;
  bool started_ = false;
  std::int64_t start_us_ = 0;
  std::uint32_t first_time_ms_ = 0;
  std::uint64_t read_errors_ = 0;
};

}  // namespace fogbot::console
