#pragma once
// The console's script format (docs/console.md): timed commands, waits on conditions and
// expectations, one statement a line. parse_script() rejects a bad script with line, column and
// reason before anything is sent; ScriptPlayer is a pure state machine that turns a parsed script,
// the time and the robot's status into what to send each tick and the expectations' results.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "console/core/commands.hpp"
#include "console/core/robot_status.hpp"

namespace fogbot::console {

enum class ConditionKind : std::uint8_t {
  pickup_done,       // succeeded, failed or cancelled
  pickup_succeeded,
  pickup_failed,
  pickup_running,
  estopped,
  fell,
  grasped,
  stopped,           // |forward speed| below 0.05 m/s and |yaw rate| below 0.05 rad/s
  state,             // liveness or mode equals a name
  speed_above,       // |forward speed| > value m/s
  speed_below,
  height_above,      // height > value m
  height_below,
  link_up,
};

struct Condition {
  ConditionKind kind = ConditionKind::link_up;
  bool negated = false;
  std::string name;  // state
  double value = 0;  // *_above, *_below
  std::string text;  // as written, for reports
};

/// pickup done, succeeded, failed or running.
bool is_pickup_condition(ConditionKind kind);
/// True when the condition holds for this status. A pickup condition, negated or not, does not hold
/// while the pickup is pending (started, not yet acknowledged by the server).
bool evaluate(const Condition& condition, const RobotStatus& status);
/// True when the condition can no longer come true by waiting ("pickup succeeded" after the pickup
/// failed or was cancelled): a waiting expectation or wait fails at once instead of timing out.
bool cannot_hold(const Condition& condition, const RobotStatus& status);

enum class StepKind : std::uint8_t {
  drive_for,      // drive L Y [H] for D
  drive_until,    // drive L Y [H] until C within D   (aborts the script on timeout)
  stop,
  estop,
  release,
  arm,
  pickup_start,
  pickup_cancel,
  wait,           // wait D
  wait_until,     // wait until C within D           (aborts the script on timeout)
  expect_now,     // expect C
  expect_within,  // expect C within D
  expect_for,     // expect C for D                  (must hold at every tick of D)
};

struct Step {
  StepKind kind = StepKind::stop;
  int line = 0;
  std::string text;  // the statement as written
  DriveSetpoint drive;
  std::int64_t duration_us = 0;  // drive/wait time, or the timeout of a condition
  Condition condition;
  ArmAction arm = ArmAction::grasp;
  std::int32_t tag_id = -1;
};

struct Script {
  std::vector<Step> steps;
};

struct ScriptError {
  int line = 0;    // 1-based
  int column = 0;  // 1-based byte column of the offending token
  std::string reason;
  [[nodiscard]] std::string to_string() const;  // "line 3, column 7: reason"
};

/// Bounds a script must respect; also the sanity limits on set-points.
struct ScriptLimits {
  std::size_t max_steps = 10'000;
  std::size_t max_line_bytes = 512;
  double max_linear_mps = 1.0;
  double max_yaw_rate_radps = 3.0;
  double max_height_rate_mps = 0.2;
  std::int64_t max_duration_us = 3'600'000'000;  // one hour
  void validate() const;
};

struct ParseResult {
  std::optional<Script> script;
  std::vector<ScriptError> errors;  // every error found, in line order (at most one per line)
  [[nodiscard]] bool ok() const { return script.has_value(); }
};

ParseResult parse_script(std::string_view text, const ScriptLimits& limits = {});

/// Parses "250ms", "1.5s", "2min". Returns nullopt on a bad or negative duration.
std::optional<std::int64_t> parse_duration_us(std::string_view token);

struct ExpectationResult {
  int line = 0;
  std::string text;
  bool passed = false;
  std::int64_t at_us = 0;  // when decided, relative to the script's start
  std::string reason;
};

struct PlayerConfig {
  double rate = 1.0;  // divides drive and wait durations (not condition timeouts)
  std::size_t max_steps_per_tick = 64;
  void validate() const;
};

enum class PlayerState : std::uint8_t { running, finished, aborted };

/// A discrete action the player asks for this tick.
struct PlayerAction {
  CommandKind kind = CommandKind::stop;
  ArmAction arm = ArmAction::grasp;
  std::int32_t tag_id = -1;
  bool operator==(const PlayerAction&) const = default;
};

struct PlayerTick {
  std::optional<DriveSetpoint> drive;  // hold this drive during this tick
  std::vector<PlayerAction> actions;
  std::vector<std::string> progress;   // human-readable lines: steps started, results
};

class ScriptPlayer {
 public:
  ScriptPlayer(Script script, PlayerConfig config = {});

  /// Advances the script to now_us given the latest robot status. A pickup start or cancel ends the
  /// tick: the caller applies it to the status (apply_own_action) before the next step is judged.
  PlayerTick tick(std::int64_t now_us, const RobotStatus& status);

  [[nodiscard]] PlayerState state() const { return state_; }
  [[nodiscard]] const std::vector<ExpectationResult>& results() const { return results_; }
  [[nodiscard]] int passed() const;
  [[nodiscard]] int failed() const;
  /// True when the script finished and every expectation and wait held.
  [[nodiscard]] bool succeeded() const { return state_ == PlayerState::finished && failed() == 0; }
  [[nodiscard]] int current_line() const;
  [[nodiscard]] std::size_t step_count() const { return script_.steps.size(); }
  [[nodiscard]] std::size_t step_index() const { return index_; }

 private:
  bool run_step(std::int64_t now_us, const RobotStatus& status, PlayerTick& out);
  void record(const Step& step, bool passed, std::int64_t now_us, std::string reason,
              PlayerTick& out);
  std::int64_t scaled(std::int64_t duration_us) const;

  Script script_;
  PlayerConfig config_;
  PlayerState state_ = PlayerState::running;
  std::size_t index_ = 0;
  bool started_ = false;
  std::int64_t start_us_ = 0;
  bool step_entered_ = false;
  std::int64_t step_start_us_ = 0;
  std::vector<ExpectationResult> results_;
};

}  // namespace fogbot::console
