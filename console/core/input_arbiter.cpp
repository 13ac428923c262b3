#include "console/core/input_arbiter.hpp"

namespace fogbot::console {

const char* to_string(InputSource source) {
  switch (source) {
    case InputSource::script: return "script";
    case InputSource::joystick: return "joystick";
    case InputSource::keyboard: return "keyboard";
  }
  return "keyboard";
}

void InputArbiterConfig::validate() const {
  keyboard.validate();
  if (joystick) joystick->validate();
}

InputArbiter::InputArbiter(InputArbiterConfig config)
    : config_(std::move(config)), keyboard_(config_.keyboard) {
  config_.validate();
  if (config_.joystick) joystick_.emplace(*config_.joystick);
}

LiveRequests InputArbiter::on_live_input(std::span<const int> keys, std::span<const JsEvent> joystick,
                                         std::int64_t now_us) {
  LiveRequests out;
  if (stopping_) return out;
  for (const int code : keys) {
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

std::vector<PlayerAction> InputArbiter::begin_shutdown(bool estop_latched) {
  if (stopping_) return {};
  stopping_ = true;
  if (estop_latched) return {};
  return {PlayerAction{CommandKind::stop}};
}

InputDecision InputArbiter::decide(std::int64_t now_us) {
  InputDecision decision;
  const std::optional<DriveSetpoint> script_drive = script_drive_;
  script_drive_.reset();
  if (stopping_) return decision;
  if (config_.script) {
    decision.in_charge = InputSource::script;
    decision.drive = script_drive;
  } else if (joystick_ && joystick_->deadman_held()) {
    decision.in_charge = InputSource::joystick;
    decision.drive = joystick_->drive();
  } else {
    decision.in_charge = InputSource::keyboard;
    decision.drive = keyboard_.drive(now_us);
  }
  return decision;
}

InputSource InputArbiter::main_input() const {
  if (config_.script) return InputSource::script;
  if (joystick_) return InputSource::joystick;
  return InputSource::keyboard;
}

}  // namespace fogbot::console
