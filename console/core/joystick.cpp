#include "console/core/joystick.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace fogbot::console {

std::array<std::uint8_t, kJsEventBytes> encode_js_event(const JsEvent& event) {
  std::array<std::uint8_t, kJsEventBytes> bytes{};
  const auto value = static_cast<std::uint16_t>(event.value);
  for (int i = 0; i < 4; ++i) bytes[static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(event.time_ms >> (8 * i));
  bytes[4] = static_cast<std::uint8_t>(value);
  bytes[5] = static_cast<std::uint8_t>(value >> 8);
  bytes[6] = event.type;
  bytes[7] = event.number;
  return bytes;
}

std::size_t JsEventParser::feed(std::span<const std::uint8_t> bytes, std::vector<JsEvent>& out) {
  std::size_t appended = 0;
  for (const std::uint8_t byte : bytes) {
    pending_[pending_size_++] = byte;
    if (pending_size_ < kJsEventBytes) continue;
    pending_size_ = 0;
    JsEvent event;
    event.time_ms = static_cast<std::uint32_t>(pending_[0]) |
                    static_cast<std::uint32_t>(pending_[1]) << 8 |
                    static_cast<std::uint32_t>(pending_[2]) << 16 |
                    static_cast<std::uint32_t>(pending_[3]) << 24;
    event.value = static_cast<std::int16_t>(static_cast<std::uint16_t>(
        pending_[4] | static_cast<std::uint16_t>(pending_[5] << 8)));
    event.type = pending_[6];
    event.number = pending_[7];
    const auto base = static_cast<std::uint8_t>(event.type & ~kJsEventInit);
    if (base != kJsEventButton && base != kJsEventAxis) {
      ++unknown_type_;
      continue;
    }
    out.push_back(event);
    ++appended;
  }
  return appended;
}

double shape_axis(std::int16_t raw, double deadzone, double expo) {
  const double x = std::clamp(static_cast<double>(raw) / 32767.0, -1.0, 1.0);
  const double magnitude = std::fabs(x);
  if (magnitude <= deadzone) return 0.0;
  const double scaled = (magnitude - deadzone) / (1.0 - deadzone);
  const double curved = (1.0 - expo) * scaled + expo * scaled * scaled * scaled;
  return std::copysign(curved, x);
}

void JoystickConfig::validate() const {
  const auto axis_ok = [](int a) { return a >= 0 && a < static_cast<int>(JoystickMapper::kMaxAxes); };
  const auto button_ok = [](int b) {
    return b >= 0 && b < static_cast<int>(JoystickMapper::kMaxButtons);
  };
  if (!axis_ok(axis_linear) || !axis_ok(axis_yaw) || !axis_ok(axis_height)) {
    throw std::invalid_argument("JoystickConfig: axis numbers must be in [0, 16)");
  }
  if (!button_ok(button_deadman) || !button_ok(button_estop) || !button_ok(button_release) ||
      !button_ok(button_pickup) || !button_ok(button_cancel) || !button_ok(button_stop)) {
    throw std::invalid_argument("JoystickConfig: button numbers must be in [0, 32)");
  }
  if (!(deadzone >= 0 && deadzone < 1)) {
    throw std::invalid_argument("JoystickConfig: deadzone must be in [0, 1)");
  }
  if (!(expo >= 0 && expo <= 1)) throw std::invalid_argument("JoystickConfig: expo must be in [0, 1]");
  if (!(max_linear_mps > 0) || !(max_yaw_rate_radps > 0) || !(max_height_rate_mps > 0)) {
    throw std::invalid_argument("JoystickConfig: maximum rates must be positive");
  }
}

JoystickMapper::JoystickMapper(JoystickConfig config) : config_(config) { config_.validate(); }

bool JoystickMapper::button(int number) const {
  return buttons_[static_cast<std::size_t>(number)];
}

double JoystickMapper::axis(int number, bool invert) const {
  const double value =
      shape_axis(axes_[static_cast<std::size_t>(number)], config_.deadzone, config_.expo);
  return invert ? -value : value;
}

std::optional<PlayerAction> JoystickMapper::on_event(const JsEvent& event) {
  const bool init = (event.type & kJsEventInit) != 0;
  const auto base = static_cast<std::uint8_t>(event.type & ~kJsEventInit);
  if (base == kJsEventAxis) {
    if (event.number >= kMaxAxes) {
      ++out_of_range_;
      return std::nullopt;
    }
    axes_[event.number] = event.value;
    return std::nullopt;
  }
  if (base != kJsEventButton) return std::nullopt;
  if (event.number >= kMaxButtons) {
    ++out_of_range_;
    return std::nullopt;
  }
  const bool pressed = event.value != 0;
  const bool edge = pressed && !buttons_[event.number];
  buttons_[event.number] = pressed;
  // The driver's initial state burst reports buttons already down: no command from those.
  if (!edge || init) return std::nullopt;
  const int n = event.number;
  if (n == config_.button_estop) return PlayerAction{CommandKind::estop};
  if (n == config_.button_release) return PlayerAction{CommandKind::estop_release};
  if (n == config_.button_pickup) return PlayerAction{CommandKind::pickup_start};
  if (n == config_.button_cancel) return PlayerAction{CommandKind::pickup_cancel};
  if (n == config_.button_stop) return PlayerAction{CommandKind::stop};
  return std::nullopt;
}

std::optional<DriveSetpoint> JoystickMapper::drive() const {
  if (!deadman_held()) return std::nullopt;
  return DriveSetpoint{axis(config_.axis_linear, config_.invert_linear) * config_.max_linear_mps,
                       axis(config_.axis_yaw, config_.invert_yaw) * config_.max_yaw_rate_radps,
                       axis(config_.axis_height, config_.invert_height) *
                           config_.max_height_rate_mps};
}

}  // namespace fogbot::console
