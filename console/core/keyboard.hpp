#pragma once
// Keyboard teleoperation. A terminal reports key presses (and autorepeats) but no releases, so a
// key counts as held until a hold time after its last press: long after a first press (the OS
// waits about 0.5 s before autorepeat starts), short after a repeat (~30 Hz repeats follow).
// The latched drive mode instead steps a velocity per press and keeps it until space.
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "console/core/commands.hpp"
#include "console/core/script.hpp"

namespace fogbot::console {

/// Key codes above Unicode for the special keys; the terminal adapter maps curses codes to these.
namespace key {
inline constexpr int up = 0x110001;
inline constexpr int down = 0x110002;
inline constexpr int left = 0x110003;
inline constexpr int right = 0x110004;
inline constexpr int page_up = 0x110005;
inline constexpr int page_down = 0x110006;
}  // namespace key

enum class KeyAction : std::uint8_t {
  forward, backward, left, right, height_up, height_down,  // held (or latched) motion
  stop, estop, estop_release, speed_up, speed_down,
  arm_grasp, arm_release, arm_clap, arm_disco, pickup_start, pickup_cancel, pickup_next_tag,
  toggle_latch, toggle_help, quit,
};

/// The key map: nullopt for an unbound key.
std::optional<KeyAction> map_key(int code);

/// One line of the help overlay.
struct KeyBinding {
  std::string keys;
  std::string help;
};
const std::vector<KeyBinding>& key_bindings();

struct HoldConfig {
  // > the ~500 ms OS repeat delay. A press this soon after the last one of the same key is an
  // autorepeat: the first repeat comes one repeat delay after the press, which this hold must cover.
  std::int64_t first_press_hold_us = 600'000;
  std::int64_t repeat_hold_us = 120'000;       // ~4 repeat periods at 30 Hz: survives 3 lost repeats
  void validate() const;
};

/// Held-key inference for one key.
class HeldKey {
 public:
  void press(std::int64_t now_us, const HoldConfig& config);
  [[nodiscard]] bool held(std::int64_t now_us) const { return pressed_ && now_us < held_until_us_; }
  [[nodiscard]] bool repeating() const { return repeating_; }
  void clear() { pressed_ = false; }

 private:
  bool pressed_ = false;
  bool repeating_ = false;
  std::int64_t last_press_us_ = 0;
  std::int64_t held_until_us_ = 0;
};

struct KeyboardConfig {
  HoldConfig hold;
  double max_linear_mps = 0.45;     // HEBI Igor demo: 0.4 to 0.5 m/s at full stick
  double max_yaw_rate_radps = 1.5;
  double height_rate_mps = 0.05;
  double speed_scale = 0.5;         // initial fraction of the maximum
  double speed_step = 0.1;
  double min_speed_scale = 0.1;
  bool latched = false;             // start in latched drive mode
  void validate() const;
};

/// What a key press asks for besides motion.
struct KeyResult {
  std::optional<KeyAction> action;        // the mapped action, if any
  std::optional<PlayerAction> command;    // a discrete command to push to the sender
  bool quit = false;
  bool toggle_help = false;
};

class KeyboardDriver {
 public:
  explicit KeyboardDriver(KeyboardConfig config = {});

  KeyResult on_key(int code, std::int64_t now_us);
  /// The drive the keys hold at now_us (nullopt: none).
  [[nodiscard]] std::optional<DriveSetpoint> drive(std::int64_t now_us) const;

  /// The tags the camera shows now (the newest detections; the first kMaxTagsInView are kept), for
  /// `t`, which steps the tag the next `p` names.
  void set_tags_in_view(std::span<const std::int32_t> ids);
  /// The tag `p` names (-1: none, the server takes the largest in view). `t` steps it through the
  /// tags in view in increasing id, then back to -1; it stays when its tag leaves the view (the
  /// pickup then searches for it).
  [[nodiscard]] std::int32_t pickup_tag() const { return pickup_tag_; }
  static constexpr std::size_t kMaxTagsInView = 8;

  [[nodiscard]] double speed_scale() const { return speed_scale_; }
  [[nodiscard]] bool latched() const { return latched_; }

 private:
  enum Motion { kForward, kBackward, kLeft, kRight, kUp, kDown, kMotionCount };
  KeyboardConfig config_;
  double speed_scale_;
  bool latched_;
  std::array<HeldKey, kMotionCount> keys_{};
  int latched_linear_ = 0;  // -1, 0, +1 steps in latched mode
  int latched_yaw_ = 0;
  std::array<std::int32_t, kMaxTagsInView> tags_in_view_{};
  std::size_t tag_count_ = 0;
  std::int32_t pickup_tag_ = -1;
};

}  // namespace fogbot::console
