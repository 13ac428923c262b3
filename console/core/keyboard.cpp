#include "console/core/keyboard.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::console {

std::optional<KeyAction> map_key(int code) {
  switch (code) {
    case 'w': case key::up: return KeyAction::forward;
    case 's': case key::down: return KeyAction::backward;
    case 'a': case key::left: return KeyAction::left;
    case 'd': case key::right: return KeyAction::right;
    case 'u': case key::page_up: return KeyAction::height_up;
    case 'j': case key::page_down: return KeyAction::height_down;
    case ' ': return KeyAction::stop;
    case 'e': case 'x': return KeyAction::estop;
    case 'R': return KeyAction::estop_release;
    case '+': case '=': return KeyAction::speed_up;
    case '-': case '_': return KeyAction::speed_down;
    case '1': return KeyAction::arm_grasp;
    case '2': return KeyAction::arm_clap;
    case '3': return KeyAction::arm_disco;
    case '4': return KeyAction::arm_release;
    case 'p': return KeyAction::pickup_start;
    case 'c': return KeyAction::pickup_cancel;
    case 't': return KeyAction::pickup_next_tag;
    case 'l': return KeyAction::toggle_latch;
    case 'h': case '?': return KeyAction::toggle_help;
    case 'q': return KeyAction::quit;
    default: return std::nullopt;
  }
}

const std::vector<KeyBinding>& key_bindings() {
  static const std::vector<KeyBinding> bindings = {
      {"w/Up s/Down", "forward / backward (held)"},
      {"a/Left d/Right", "turn left / right (held)"},
      {"u/PgUp j/PgDn", "raise / lower (held)"},
      {"space", "stop (3 copies), clears latched drive"},
      {"e or x", "latch the e-stop"},
      {"R (shift)", "release the e-stop"},
      {"+ / -", "speed scale up / down"},
      {"1 2 3 4", "arm: grasp, clap, disco, release"},
      {"p / c", "start / cancel automatic pickup (of the tag t chose)"},
      {"t", "pickup tag: next tag in view, then any (the largest)"},
      {"l", "toggle latched drive mode"},
      {"h or ?", "this help"},
      {"q", "quit (sends a stop)"},
  };
  return bindings;
}

void HoldConfig::validate() const {
  if (first_press_hold_us <= 0 || repeat_hold_us <= 0) {
    throw std::invalid_argument("HoldConfig: hold times must be positive");
  }
  if (repeat_hold_us > first_press_hold_us) {
    throw std::invalid_argument("HoldConfig: repeat_hold_us must not exceed first_press_hold_us");
  }
}

void HeldKey::press(std::int64_t now_us, const HoldConfig& config) {
  repeating_ = pressed_ && now_us - last_press_us_ <= config.first_press_hold_us;
  pressed_ = true;
  last_press_us_ = now_us;
  held_until_us_ = now_us + (repeating_ ? config.repeat_hold_us : config.first_press_hold_us);
}

void KeyboardConfig::validate() const {
  hold.validate();
  if (!(max_linear_mps > 0) || !(max_yaw_rate_radps > 0) || !(height_rate_mps > 0)) {
    throw std::invalid_argument("KeyboardConfig: speeds must be positive");
  }
  if (!(min_speed_scale > 0) || min_speed_scale > 1 || !(speed_step > 0) ||
      speed_scale < min_speed_scale || speed_scale > 1) {
    throw std::invalid_argument(
        "KeyboardConfig: need 0 < min_speed_scale <= speed_scale <= 1 and speed_step > 0");
  }
}

KeyboardDriver::KeyboardDriver(KeyboardConfig config)
    : config_(config), speed_scale_(config.speed_scale), latched_(config.latched) {
  config_.validate();
}

KeyResult KeyboardDriver::on_key(int code, std::int64_t now_us) {
  KeyResult result;
  result.action = map_key(code);
  if (!result.action) return result;
  const auto motion = [&](Motion m, int* latched_axis, int step) {
    if (latched_ && latched_axis != nullptr) {
      *latched_axis = std::clamp(*latched_axis + step, -1, 1);
    } else {
      keys_[m].press(now_us, config_.hold);
    }
  };
  switch (*result.action) {
    case KeyAction::forward: motion(kForward, &latched_linear_, +1); break;
    case KeyAction::backward: motion(kBackward, &latched_linear_, -1); break;
    case KeyAction::left: motion(kLeft, &latched_yaw_, +1); break;
    case KeyAction::right: motion(kRight, &latched_yaw_, -1); break;
    case KeyAction::height_up: motion(kUp, nullptr, 0); break;
    case KeyAction::height_down: motion(kDown, nullptr, 0); break;
    case KeyAction::stop:
      for (auto& k : keys_) k.clear();
      latched_linear_ = latched_yaw_ = 0;
      result.command = PlayerAction{CommandKind::stop};
      break;
    case KeyAction::estop:
      for (auto& k : keys_) k.clear();
      latched_linear_ = latched_yaw_ = 0;
      result.command = PlayerAction{CommandKind::estop};
      break;
    case KeyAction::estop_release: result.command = PlayerAction{CommandKind::estop_release}; break;
    case KeyAction::speed_up:
      speed_scale_ = std::min(1.0, speed_scale_ + config_.speed_step);
      break;
    case KeyAction::speed_down:
      speed_scale_ = std::max(config_.min_speed_scale, speed_scale_ - config_.speed_step);
      break;
    case KeyAction::arm_grasp: result.command = PlayerAction{CommandKind::arm, ArmAction::grasp}; break;
    case KeyAction::arm_release:
      result.command = PlayerAction{CommandKind::arm, ArmAction::release};
      break;
    case KeyAction::arm_clap: result.command = PlayerAction{CommandKind::arm, ArmAction::clap}; break;
    case KeyAction::arm_disco: result.command = PlayerAction{CommandKind::arm, ArmAction::disco}; break;
    case KeyAction::pickup_start:
      result.command = PlayerAction{CommandKind::pickup_start, ArmAction::grasp, pickup_tag_};
      break;
    case KeyAction::pickup_next_tag: {
      // The smallest id in view above the current one; none: back to any.
      std::int32_t next = -1;
      for (std::size_t i = 0; i < tag_count_; ++i) {
        const std::int32_t id = tags_in_view_[i];
        if (id > pickup_tag_ && (next < 0 || id < next)) next = id;
      }
      pickup_tag_ = next;
      break;
    }
    case KeyAction::pickup_cancel: result.command = PlayerAction{CommandKind::pickup_cancel}; break;
    case KeyAction::toggle_latch:
      latched_ = !latched_;
      latched_linear_ = latched_yaw_ = 0;
      for (auto& k : keys_) k.clear();
      break;
    case KeyAction::toggle_help: result.toggle_help = true; break;
    case KeyAction::quit:
      result.quit = true;
      result.command = PlayerAction{CommandKind::stop};
      break;
  }
  return result;
}

void KeyboardDriver::set_tags_in_view(std::span<const std::int32_t> ids) {
  tag_count_ = std::min(ids.size(), tags_in_view_.size());
  std::copy_n(ids.begin(), tag_count_, tags_in_view_.begin());
}

std::optional<DriveSetpoint> KeyboardDriver::drive(std::int64_t now_us) const {
  const auto held = [&](Motion m) { return keys_[m].held(now_us) ? 1 : 0; };
  const int linear = latched_ ? latched_linear_ : held(kForward) - held(kBackward);
  const int yaw = latched_ ? latched_yaw_ : held(kLeft) - held(kRight);
  const int height = held(kUp) - held(kDown);
  const bool any = latched_ ? (linear != 0 || yaw != 0 || height != 0)
                            : std::any_of(keys_.begin(), keys_.end(),
                                          [&](const HeldKey& k) { return k.held(now_us); });
  if (!any) return std::nullopt;
  return DriveSetpoint{linear * config_.max_linear_mps * speed_scale_,
                       yaw * config_.max_yaw_rate_radps * speed_scale_,
                       height * config_.height_rate_mps};
}

}  // namespace fogbot::console
