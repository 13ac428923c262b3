#pragma once
// The Linux joystick API (linux/joystick.h, struct js_event: u32 time ms, s16 value, u8 type,
// u8 number; 8 bytes, native little-endian on our targets) parsed from bytes, so that a test or a
// replay file can feed the same parser as /dev/input/jsN. Shaping (deadzone, expo) and the mapping
// to drive and buttons are pure.
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "console/core/commands.hpp"
#include "console/core/script.hpp"

namespace fogbot::console {

inline constexpr std::uint8_t kJsEventButton = 0x01;
inline constexpr std::uint8_t kJsEventAxis = 0x02;
inline constexpr std::uint8_t kJsEventInit = 0x80;
inline constexpr std::size_t kJsEventBytes = 8;

struct JsEvent {
  std::uint32_t time_ms = 0;
  std::int16_t value = 0;
  std::uint8_t type = 0;
  std::uint8_t number = 0;
  bool operator==(const JsEvent&) const = default;
};

/// Serialises an event the way the kernel does (for tests and replay files).
std::array<std::uint8_t, kJsEventBytes> encode_js_event(const JsEvent& event);

/// Reassembles 8-byte records from arbitrary read() chunks; keeps at most 7 pending bytes.
class JsEventParser {
 public:
  /// Appends the parsed events to `out`; returns how many were appended.
  std::size_t feed(std::span<const std::uint8_t> bytes, std::vector<JsEvent>& out);
  [[nodiscard]] std::size_t pending_bytes() const { return pending_size_; }
  [[nodiscard]] std::uint64_t unknown_type() const { return unknown_type_; }

 private:
  std::array<std::uint8_t, kJsEventBytes> pending_{};
  std::size_t pending_size_ = 0;
  std::uint64_t unknown_type_ = 0;
};

/// Raw axis (-32767..32767) to [-1, 1]: a deadzone around zero (rescaled so the output is
/// continuous), then an expo curve y = (1 - e) x + e x^3.
double shape_axis(std::int16_t raw, double deadzone, double expo);

struct JoystickConfig {
  int axis_linear = 1;     // left stick vertical (up is negative on most pads)
  int axis_yaw = 0;        // left stick horizontal (left is negative)
  int axis_height = 4;     // right stick vertical
  bool invert_linear = true;
  bool invert_yaw = true;
  bool invert_height = true;
  double deadzone = 0.06;  // HEBI Igor demo deadzone
  double expo = 0.3;
  double max_linear_mps = 0.45;
  double max_yaw_rate_radps = 1.5;
  double max_height_rate_mps = 0.05;
  int button_deadman = 4;  // LB: drive only while held
  int button_estop = 1;    // B
  int button_release = 7;  // Start: release the e-stop
  int button_pickup = 0;   // A
  int button_cancel = 2;   // X
  int button_stop = 3;     // Y: explicit stop
  void validate() const;
};

/// Tracks axes and buttons, gives the drive while the deadman is held and the discrete commands
/// on button presses. A release of the deadman yields nullopt drive, which the sender turns into
/// an explicit stop.
class JoystickMapper {
 public:
  static constexpr std::size_t kMaxAxes = 16;
  static constexpr std::size_t kMaxButtons = 32;

  explicit JoystickMapper(JoystickConfig config = {});

  /// Applies one event; returns a discrete command for a button press edge.
  std::optional<PlayerAction> on_event(const JsEvent& event);
  [[nodiscard]] std::optional<DriveSetpoint> drive() const;
  [[nodiscard]] bool deadman_held() const { return button(config_.button_deadman); }
  [[nodiscard]] std::uint64_t out_of_range() const { return out_of_range_; }

 private:
  [[nodiscard]] bool button(int number) const;
  [[nodiscard]] double axis(int number, bool invert) const;

  JoystickConfig config_;
  std::array<std::int16_t, kMaxAxes> axes_{};
  std::array<bool, kMaxButtons> buttons_{};
  std::uint64_t out_of_range_ = 0;
};

}  // namespace fogbot::console
