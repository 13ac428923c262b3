#include "console/core/command_log.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace fogbot::console {
namespace {

double round2(double value) {
  const double r = std::round(value * 100.0) / 100.0;
  return r == 0.0 ? 0.0 : r;  // no "-0.00"
}

DriveSetpoint rounded(const DriveSetpoint& drive) {
  return DriveSetpoint{round2(drive.linear_mps), round2(drive.yaw_rate_radps),
                       round2(drive.height_rate_mps)};
}

std::string number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2f", value);
  return buffer;
}

}  // namespace

std::string format_duration(std::int64_t duration_us) {
  return std::to_string((duration_us + 500) / 1000) + "ms";
}

CommandLogWriter::CommandLogWriter(std::size_t max_lines) : max_lines_(max_lines) {
  if (max_lines_ < 2) throw std::invalid_argument("CommandLogWriter: max_lines must be at least 2");
}

void CommandLogWriter::emit(std::string line) {
  if (lines_.size() + 1 >= max_lines_) {
    truncated_ = true;
    return;
  }
  lines_.push_back(std::move(line));
}

void CommandLogWriter::emit_wait_until(std::int64_t now_us) {
  if (now_us - cursor_us_ >= 1000) emit("wait " + format_duration(now_us - cursor_us_));
  cursor_us_ = now_us;
}

void CommandLogWriter::close_segment(std::int64_t now_us) {
  if (!segment_) return;
  emit_wait_until(segment_start_us_);
  const auto& d = *segment_;
  // Built by appending: GCC 12 warns falsely (-Wrestrict) on "literal" + std::string&&.
  std::string line = "drive ";
  line += number(d.linear_mps);
  line += ' ';
  line += number(d.yaw_rate_radps);
  if (d.height_rate_mps != 0.0) {
    line += ' ';
    line += number(d.height_rate_mps);
  }
  line += " for ";
  line += format_duration(now_us - segment_start_us_);
  emit(std::move(line));
  cursor_us_ = now_us;
  segment_.reset();
}

void CommandLogWriter::on_drive(std::int64_t now_us, std::optional<DriveSetpoint> drive) {
  if (!started_) {
    started_ = true;
    cursor_us_ = now_us;
  }
  std::optional<DriveSetpoint> value;
  if (drive) value = rounded(*drive);
  if (value == segment_) return;
  close_segment(now_us);
  if (value) {
    segment_ = value;
    segment_start_us_ = now_us;
  }
}

void CommandLogWriter::on_action(std::int64_t now_us, CommandKind kind, ArmAction arm,
                                 std::int32_t tag_id) {
  if (!started_) {
    started_ = true;
    cursor_us_ = now_us;
  }
  if (kind == CommandKind::drive) return;
  close_segment(now_us);
  emit_wait_until(now_us);
  switch (kind) {
    case CommandKind::drive: break;
    case CommandKind::stop: emit("stop"); break;
    case CommandKind::estop: emit("estop"); break;
    case CommandKind::estop_release: emit("release"); break;
    case CommandKind::arm: emit(std::string("arm ") + to_string(arm)); break;
    case CommandKind::pickup_start:
      emit(tag_id >= 0 ? "pickup start " + std::to_string(tag_id) : "pickup start");
      break;
    case CommandKind::pickup_cancel: emit("pickup cancel"); break;
  }
}

std::string CommandLogWriter::finish(std::int64_t now_us) {
  close_segment(now_us);
  std::string text = "# fogbot-console command log\n";
  for (const auto& line : lines_) text += line + "\n";
  if (truncated_) text += "# log truncated\n";
  return text;
}

}  // namespace fogbot::console
