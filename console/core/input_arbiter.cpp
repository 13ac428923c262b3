#include "console/core/input_arbiter.hpp"

#include <stdexcept>

namespace fogbot::console {

const char* to_string(InputSource source) {
  switch (source) {
    case InputSource::script: return "script";
    case InputSource::joystick: return "joystick";
    case InputSource::keyboard: return "keyboard";
    case InputSource::foxglove: return "foxglove";
    case InputSource::none: return "none (observing)";
  }
  return "keyboard";
}

void InputArbiterConfig::validate() const {
  keyboard.validate();
  if (joystick) joystick->validate();
  if (remote) remote->validate();
  if (observe && (script || joystick || remote)) {
    throw std::invalid_argument("InputArbiterConfig: an observer has no script, joystick or remote teleop");
  }
}

InputArbiter::InputArbiter(InputArbiterConfig config)
    : config_(std::move(config)), keyboard_(config_.keyboard) {
  config_.validate();
  if (config_.joystick) joystick_.emplace(*config_.joystick);
  if (config_.remote) remote_.emplace(*config_.remote);
}

LiveRequests InputArbiter::on_live_input(std::span<const int> keys, std::span<const JsEvent> joystick,
                                         std::int64_t now_us) {
  LiveRequests out;
  if (stopping_) return out;
  for (const int code : keys) {
    if (config_.observe) {
      // An observer's keys only quit and toggle the help: no motion, no command.
      const std::optional<KeyAction> action = map_key(code);
      if (action == KeyAction::toggle_help) out.toggle_help = !out.toggle_help;
      if (action == KeyAction::quit) out.quit = true;
      continue;
    }
    const KeyResult result = keyboard_.on_key(code, now_us);
    if (result.toggle_help) out.toggle_help = !out.toggle_help;
    if (result.command) out.actions.push_back(*result.command);
    if (result.quit) out.quit = true;
  }
  if (joystick_) {
    for (const JsEvent& event : joystick) {
      if (auto action = joystick_->on_event(event)) out.actions.push_back(*action);
    }
  }
  return out;
}

std::vector<PlayerAction> InputArbiter::on_script(const PlayerTick& tick) {
  if (config_.script) script_drive_ = tick.drive;
  return tick.actions;
}

TwistResult InputArbiter::on_remote_twist(std::string_view json, std::int64_t now_us) {
  if (!remote_ || config_.script || stopping_) return TwistResult::rejected;
  return remote_->on_twist(json, now_us);
}

std::vector<PlayerAction> InputArbiter::begin_shutdown(bool estop_latched) {
  if (stopping_) return {};
  stopping_ = true;
  if (remote_) remote_->clear();
  if (estop_latched || config_.observe) return {};
  return {PlayerAction{CommandKind::stop}};
}

InputDecision InputArbiter::decide(std::int64_t now_us) {
  InputDecision decision;
  const std::optional<DriveSetpoint> script_drive = script_drive_;
  script_drive_.reset();
  if (stopping_ || config_.observe) return decision;
  if (config_.script) {
    decision.in_charge = InputSource::script;
    decision.drive = script_drive;
  } else if (joystick_ && joystick_->deadman_held()) {
    decision.in_charge = InputSource::joystick;
    decision.drive = joystick_->drive();
  } else if (auto keys = keyboard_.drive(now_us); keys || !remote_) {
    decision.in_charge = InputSource::keyboard;
    decision.drive = keys;
  } else if (auto twist = remote_->drive(now_us)) {
    decision.in_charge = InputSource::foxglove;
    decision.drive = twist;
  } else {
    decision.in_charge = InputSource::keyboard;
  }
  return decision;
}

InputSource InputArbiter::main_input() const {
  if (config_.observe) return InputSource::none;
  if (config_.script) return InputSource::script;
  if (joystick_) return InputSource::joystick;
  return InputSource::keyboard;
}

}  // namespace fogbot::console
