#pragma once
// Writes the operator's actions of a session as a script (docs/console.md), so that a recorded
// teleoperation can be played back with --script. Drive set-points are rounded to 0.01 and merged
// while equal; gaps become `wait` statements.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "console/core/commands.hpp"

namespace fogbot::console {

class CommandLogWriter {
 public:
  explicit CommandLogWriter(std::size_t max_lines = 100'000);

  /// Called every tick with the drive the inputs hold (before the e-stop suppresses it).
  void on_drive(std::int64_t now_us, std::optional<DriveSetpoint> drive);
  /// Called once per operator action (not per copy).
  void on_action(std::int64_t now_us, CommandKind kind, ArmAction arm = ArmAction::grasp,
                 std::int32_t tag_id = -1);
  /// Closes the open drive segment and returns the script text.
  std::string finish(std::int64_t now_us);

  [[nodiscard]] bool truncated() const { return truncated_; }
  [[nodiscard]] const std::vector<std::string>& lines() const { return lines_; }

 private:
  void close_segment(std::int64_t now_us);
  void emit_wait_until(std::int64_t now_us);
  void emit(std::string line);

  std::size_t max_lines_;
  std::vector<std::string> lines_;
  bool truncated_ = false;
  bool started_ = false;
  std::int64_t cursor_us_ = 0;  // time up to which the log accounts for
  std::optional<DriveSetpoint> segment_;
  std::int64_t segment_start_us_ = 0;
};

/// "1234ms" for a duration in microseconds, rounded to the millisecond.
std::string format_duration(std::int64_t duration_us);

}  // namespace fogbot::console
