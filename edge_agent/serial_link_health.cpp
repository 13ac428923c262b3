#include "edge_agent/serial_link_health.hpp"

#include <stdexcept>

namespace fogbot::edge {

void SerialLinkConfig::validate() const {
  if (silence_us <= 0) throw std::invalid_argument("serial link: silence_us must be > 0");
  if (reopen_period_us <= 0) throw std::invalid_argument("serial link: reopen_period_us must be > 0");
  if (garbage_warning_us <= 0) throw std::invalid_argument("serial link: garbage_warning_us must be > 0");
}

const char* to_string(SerialLinkDown why) {
  switch (why) {
    case SerialLinkDown::none: return "none";
    case SerialLinkDown::device_closed: return "device_closed";
    case SerialLinkDown::never_heard: return "never_heard";
    case SerialLinkDown::silent: return "silent";
    case SerialLinkDown::controller_not_hearing: return "controller_not_hearing";
  }
  return "none";
}

SerialLinkHealth::SerialLinkHealth(const SerialLinkConfig& config) : config_(config) { config_.validate(); }

void SerialLinkHealth::on_opened(std::int64_t now_us) {
  open_ = true;
  ++counters_.reopens;
  // What was heard before the device closed says nothing about the device now.
  heard_ = false;
  following_ = false;
  bytes_since_frame_ = false;
  warned_ = false;
  last_state_us_ = now_us;
}

void SerialLinkHealth::on_closed(std::int64_t now_us) {
  if (!open_) return;
  open_ = false;
  ++counters_.closes;
  next_reopen_us_ = now_us + config_.reopen_period_us;
}

void SerialLinkHealth::on_bytes(std::int64_t now_us) {
  if (bytes_since_frame_) return;
  bytes_since_frame_ = true;
  first_unframed_byte_us_ = now_us;
}

void SerialLinkHealth::on_frame(std::int64_t /*now_us*/) {
  bytes_since_frame_ = false;
  warned_ = false;
}

void SerialLinkHealth::on_state(bool controller_following, std::int64_t now_us) {
  on_frame(now_us);
  heard_ = true;
  following_ = controller_following;
  last_state_us_ = now_us;
}

SerialLinkDown SerialLinkHealth::why_down(std::int64_t now_us) const {
  if (!open_) return SerialLinkDown::device_closed;
  if (!heard_) return SerialLinkDown::never_heard;
  if (now_us - last_state_us_ >= config_.silence_us) return SerialLinkDown::silent;
  if (!following_) return SerialLinkDown::controller_not_hearing;
  return SerialLinkDown::none;
}

bool SerialLinkHealth::reopen_due(std::int64_t now_us) {
  if (open_ || now_us < next_reopen_us_) return false;
  next_reopen_us_ = now_us + config_.reopen_period_us;
  ++counters_.reopen_attempts;
  return true;
}

bool SerialLinkHealth::garbage_warning_due(std::int64_t now_us) {
  if (!open_ || warned_ || !bytes_since_frame_ || now_us - first_unframed_byte_us_ < config_.garbage_warning_us) {
    return false;
  }
  warned_ = true;
  ++counters_.garbage_warnings;
  return true;
}

}  // namespace fogbot::edge
