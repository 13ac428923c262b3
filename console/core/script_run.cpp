#include "console/core/script_run.hpp"

#include <stdexcept>

namespace fogbot::console {

void ScriptRunConfig::validate() const {
  player.validate();
  if (start_timeout_us <= 0) throw std::invalid_argument("ScriptRunConfig: start_timeout_us must be positive");
}

ScriptRun::ScriptRun(Script script, ScriptRunConfig config, std::int64_t start_us)
    : config_(config), player_(std::move(script), config_.player), start_us_(start_us) {
  config_.validate();
}

ScriptRunTick ScriptRun::tick(std::int64_t now_us, bool session_up, const RobotStatus& status) {
  ScriptRunTick out;
  if (failed_to_start_ || (started_ && player_.state() != PlayerState::running)) return out;
  if (!started_) {
    if (session_up && status.telemetry_seen) {
      started_ = true;
      out.events.emplace_back("script started");
    } else if (now_us - start_us_ > config_.start_timeout_us) {
      failed_to_start_ = true;
      out.events.emplace_back("script not started: no session with telemetry within the start timeout");
      out.over = true;
      return out;
    } else {
      return out;
    }
  }
  if (player_.state() != PlayerState::running) {  // a script of comments only: nothing to play
    out.events.emplace_back("script finished: 0 passed, 0 failed");
    out.over = true;
    return out;
  }
  out.played = player_.tick(now_us, status);
  for (const auto& line : out.played->progress) out.events.push_back(line);
  out.over = player_.state() != PlayerState::running;
  return out;
}

std::string ScriptRun::progress_line() const {
  return "script line " + std::to_string(player_.current_line()) + "  " + std::to_string(player_.passed()) +
         " passed " + std::to_string(player_.failed()) + " failed";
}

const char* ScriptRun::state_name() const {
  if (failed_to_start_) return "not_started";
  switch (player_.state()) {
    case PlayerState::finished: return "finished";
    case PlayerState::aborted: return "aborted";
    case PlayerState::running: return "interrupted";
  }
  return "interrupted";
}

int ScriptRun::failed() const {
  const bool cut_short = !failed_to_start_ && player_.state() == PlayerState::running;
  return player_.failed() + (failed_to_start_ || cut_short ? 1 : 0);
}

int ScriptRun::exit_status() const { return !failed_to_start_ && player_.succeeded() ? 0 : 1; }

}  // namespace fogbot::console
