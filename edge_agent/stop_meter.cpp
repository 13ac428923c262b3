#include "edge_agent/stop_meter.hpp"

#include <cmath>

namespace fogbot::edge {
namespace {
bool moving(const Setpoint& s) { return std::abs(s.linear_mps) > 1e-4F || std::abs(s.yaw_rate_radps) > 1e-4F; }
}  // namespace

void StopMeter::begin(const std::string& cause, std::int64_t origin_us, std::int64_t now_us, bool was_moving) {
  if (!was_moving) return;  // a stop of a robot at rest has no latency to speak of
  auto& list = samples_[cause];
  if (list.size() >= kMaxSamples) {
    ++dropped_;
    return;
  }
  list.push_back(Sample{static_cast<double>(now_us - origin_us) / 1000.0, -1});
  open_ = true;
  current_ = Open{cause, origin_us};
}

void StopMeter::on_tick(const TickOutput& out, std::int64_t now_us) {
  for (std::size_t i = 0; i < out.event_count; ++i) {
    const auto& e = out.events[i];
    switch (e.kind) {
      case EdgeEvent::stop_received: begin("explicit", stop_sent_us_, e.at_us, was_moving_); break;
      case EdgeEvent::window_expired:
        // The cloud controller's 4 Hz source has a window of a different scale: report it apart.
        begin(e.source && *e.source == Source::pickup ? "window_pickup" : "window", last_command_sent_us_, e.at_us,
              was_moving_);
        break;
      case EdgeEvent::estop_latched: begin("estop", stop_sent_us_, e.at_us, was_moving_); break;
      case EdgeEvent::link_lost: begin("link_lost", last_command_sent_us_, e.at_us, was_moving_); break;
      case EdgeEvent::deadman_released: begin("deadman", last_command_sent_us_, e.at_us, was_moving_); break;
      default: break;
    }
  }
  const bool now_moving = moving(out.setpoint);
  if (open_ && !now_moving) {
    auto& list = samples_[current_.cause];
    if (!list.empty()) list.back().to_zero_ms = static_cast<double>(now_us - current_.origin_us) / 1000.0;
    open_ = false;
  }
  if (open_ && out.state == LivenessState::active) open_ = false;  // motion resumed before reaching zero
  was_moving_ = now_moving;
}

}  // namespace fogbot::edge
