#include <cmath>
#include <stdexcept>

#include "console/core/script.hpp"

namespace fogbot::console {

const char* to_string(PickupOutcome outcome) {
  switch (outcome) {
    case PickupOutcome::none: return "none";
    case PickupOutcome::pending: return "pending";
    case PickupOutcome::running: return "running";
    case PickupOutcome::succeeded: return "succeeded";
    case PickupOutcome::failed: return "failed";
    case PickupOutcome::cancelled: return "cancelled";
  }
  return "?";
}

bool is_pickup_condition(ConditionKind kind) {
  return kind == ConditionKind::pickup_done || kind == ConditionKind::pickup_succeeded ||
         kind == ConditionKind::pickup_failed || kind == ConditionKind::pickup_running;
}

bool evaluate(const Condition& condition, const RobotStatus& status) {
  // A started pickup the server has not acknowledged yet is neither running nor ended: a condition on
  // it, negated or not, holds only once the server has said which.
  if (is_pickup_condition(condition.kind) && status.pickup == PickupOutcome::pending) return false;
  bool value = false;
  switch (condition.kind) {
    case ConditionKind::pickup_done:
      value = status.pickup == PickupOutcome::succeeded || status.pickup == PickupOutcome::failed ||
              status.pickup == PickupOutcome::cancelled;
      break;
    case ConditionKind::pickup_succeeded: value = status.pickup == PickupOutcome::succeeded; break;
    case ConditionKind::pickup_failed: value = status.pickup == PickupOutcome::failed; break;
    case ConditionKind::pickup_running: value = status.pickup == PickupOutcome::running; break;
    case ConditionKind::estopped: value = status.estopped; break;
    case ConditionKind::fell: value = status.fell; break;
    case ConditionKind::grasped: value = status.box_grasped; break;
    case ConditionKind::stopped:
      value = status.telemetry_seen && std::fabs(status.linear_mps) < 0.05 &&
              std::fabs(status.yaw_rate_radps) < 0.05;
      break;
    case ConditionKind::state:
      value = status.liveness == condition.name || status.mode == condition.name;
      break;
    case ConditionKind::speed_above:
      value = status.telemetry_seen && std::fabs(status.linear_mps) > condition.value;
      break;
    case ConditionKind::speed_below:
      value = status.telemetry_seen && std::fabs(status.linear_mps) < condition.value;
      break;
    case ConditionKind::height_above:
      value = status.telemetry_seen && status.height_m > condition.value;
      break;
    case ConditionKind::height_below:
      value = status.telemetry_seen && status.height_m < condition.value;
      break;
    case ConditionKind::link_up: value = status.link_up; break;
  }
  return condition.negated ? !value : value;
}

bool cannot_hold(const Condition& condition, const RobotStatus& status) {
  // A pickup that has ended otherwise will not succeed any more (until a new start, which a
  // waiting script cannot send).
  return condition.kind == ConditionKind::pickup_succeeded && !condition.negated &&
         (status.pickup == PickupOutcome::failed || status.pickup == PickupOutcome::cancelled);
}

void PlayerConfig::validate() const {
  if (!(rate > 0) || !std::isfinite(rate) || rate > 100) {
    throw std::invalid_argument("PlayerConfig: rate must be in (0, 100]");
  }
  if (max_steps_per_tick == 0) {
    throw std::invalid_argument("PlayerConfig: max_steps_per_tick must be positive");
  }
}

ScriptPlayer::ScriptPlayer(Script script, PlayerConfig config)
    : script_(std::move(script)), config_(config) {
  config_.validate();
  if (script_.steps.empty()) state_ = PlayerState::finished;
}

int ScriptPlayer::passed() const {
  int n = 0;
  for (const auto& result : results_) n += result.passed ? 1 : 0;
  return n;
}

int ScriptPlayer::failed() const { return static_cast<int>(results_.size()) - passed(); }

int ScriptPlayer::current_line() const {
  return index_ < script_.steps.size() ? script_.steps[index_].line : 0;
}

std::int64_t ScriptPlayer::scaled(std::int64_t duration_us) const {
  return static_cast<std::int64_t>(std::llround(static_cast<double>(duration_us) / config_.rate));
}

void ScriptPlayer::record(const Step& step, bool passed, std::int64_t now_us, std::string reason,
                          PlayerTick& out) {
  ExpectationResult result{step.line, step.text, passed, now_us - start_us_, std::move(reason)};
  out.progress.push_back(std::string(passed ? "PASS" : "FAIL") + " line " +
                         std::to_string(step.line) + ": " + step.text +
                         (result.reason.empty() ? "" : " (" + result.reason + ")"));
  results_.push_back(std::move(result));
}

PlayerTick ScriptPlayer::tick(std::int64_t now_us, const RobotStatus& status) {
  PlayerTick out;
  if (state_ != PlayerState::running) return out;
  if (!started_) {
    started_ = true;
    start_us_ = now_us;
  }
  // Instant steps complete in the same tick, timed ones hold it; the bound keeps a script of
  // thousands of instant steps from stalling one tick.
  for (std::size_t n = 0; n < config_.max_steps_per_tick && state_ == PlayerState::running; ++n) {
    if (!run_step(now_us, status, out)) break;
    const StepKind done = script_.steps[index_].kind;
    ++index_;
    step_entered_ = false;
    if (index_ >= script_.steps.size()) {
      state_ = PlayerState::finished;
      out.progress.push_back("script finished: " + std::to_string(passed()) + " passed, " +
                             std::to_string(failed()) + " failed");
    }
    // The status this tick was given predates a pickup start or cancel: the steps after one are
    // judged from the next tick, on the status the program has updated with it (apply_own_action).
    if (done == StepKind::pickup_start || done == StepKind::pickup_cancel) break;
  }
  return out;
}

// Returns true when the step is complete (the next one may run in this tick).
bool ScriptPlayer::run_step(std::int64_t now_us, const RobotStatus& status, PlayerTick& out) {
  const Step& step = script_.steps[index_];
  if (!step_entered_) {
    step_entered_ = true;
    step_start_us_ = now_us;
    out.progress.push_back("line " + std::to_string(step.line) + ": " + step.text);
  }
  const std::int64_t elapsed_us = now_us - step_start_us_;
  const auto action = [&](CommandKind kind) {
    out.actions.push_back(PlayerAction{kind, step.arm, step.tag_id});
    return true;
  };
  switch (step.kind) {
    case StepKind::drive_for:
      if (elapsed_us >= scaled(step.duration_us)) return true;
      out.drive = step.drive;
      return false;
    case StepKind::drive_until:
      if (evaluate(step.condition, status)) return true;
      if (elapsed_us >= step.duration_us) {
        record(step, false, now_us, "timed out", out);
        state_ = PlayerState::aborted;
        out.actions.push_back(PlayerAction{CommandKind::stop});
        out.progress.push_back("script aborted at line " + std::to_string(step.line));
        return false;
      }
      out.drive = step.drive;
      return false;
    case StepKind::stop: return action(CommandKind::stop);
    case StepKind::estop: return action(CommandKind::estop);
    case StepKind::release: return action(CommandKind::estop_release);
    case StepKind::arm: return action(CommandKind::arm);
    case StepKind::pickup_start: return action(CommandKind::pickup_start);
    case StepKind::pickup_cancel: return action(CommandKind::pickup_cancel);
    case StepKind::wait: return elapsed_us >= scaled(step.duration_us);
    case StepKind::wait_until:
      if (evaluate(step.condition, status)) return true;
      if (elapsed_us >= step.duration_us || cannot_hold(step.condition, status)) {
        record(step, false, now_us,
               cannot_hold(step.condition, status) ? std::string("pickup ") + to_string(status.pickup)
                                                   : "timed out",
               out);
        state_ = PlayerState::aborted;
        out.actions.push_back(PlayerAction{CommandKind::stop});
        out.progress.push_back("script aborted at line " + std::to_string(step.line));
      }
      return false;
    case StepKind::expect_now: {
      const bool ok = evaluate(step.condition, status);
      record(step, ok, now_us, ok ? "" : "condition false", out);
      return true;
    }
    case StepKind::expect_within:
      if (evaluate(step.condition, status)) {
        record(step, true, now_us, "", out);
        return true;
      }
      if (cannot_hold(step.condition, status)) {
        record(step, false, now_us, std::string("pickup ") + to_string(status.pickup), out);
        return true;
      }
      if (elapsed_us >= step.duration_us) {
        record(step, false, now_us, "timed out", out);
        return true;
      }
      return false;
    case StepKind::expect_for:
      if (!evaluate(step.condition, status)) {
        record(step, false, now_us,
               "condition false after " + std::to_string(elapsed_us / 1000) + " ms", out);
        return true;
      }
      if (elapsed_us >= step.duration_us) {
        record(step, true, now_us, "", out);
        return true;
      }
      return false;
  }
  return true;
}

}  // namespace fogbot::console
