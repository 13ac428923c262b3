#pragma once
// One script's run in the console: it waits for the link (the session up and the robot's first
// telemetry, so that its timings mean something), fails to start after a timeout, plays, and says
// when the run is over. It also decides what the run counts as in the report and the exit status:
// a script that never started, or was cut short (a signal, q), counts one failed expectation more.
// Pure: time is an argument.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "console/core/robot_status.hpp"
#include "console/core/script.hpp"

namespace fogbot::console {

struct ScriptRunConfig {
  PlayerConfig player;
  std::int64_t start_timeout_us = 10'000'000;  // no session with telemetry by then: not started
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// What one tick of the run gives.
struct ScriptRunTick {
  std::optional<PlayerTick> played;  // the player's output, on the ticks it ran
  std::vector<std::string> events;   // lines for the operator's event list, in order
  bool over = false;                 // the run has just ended: the console shuts down
};

class ScriptRun {
 public:
  /// `start_us` is when the console started (the start timeout counts from it). Validates.
  ScriptRun(Script script, ScriptRunConfig config, std::int64_t start_us);

  /// Advances the run at now_us. The script starts on the first tick with the session up and
  /// telemetry seen; a script that is no longer running gives nothing.
  ScriptRunTick tick(std::int64_t now_us, bool session_up, const RobotStatus& status);

  /// "script line N  P passed F failed", for the screen.
  [[nodiscard]] std::string progress_line() const;
  /// The report's script state: not_started, finished, aborted, or interrupted (cut short).
  [[nodiscard]] const char* state_name() const;
  [[nodiscard]] int passed() const { return player_.passed(); }
  /// The player's failed expectations, plus one for a run that never started or was cut short.
  [[nodiscard]] int failed() const;
  /// 0 when the script finished and every expectation held, 1 otherwise.
  [[nodiscard]] int exit_status() const;
  [[nodiscard]] bool started() const { return started_; }
  [[nodiscard]] bool failed_to_start() const { return failed_to_start_; }
  [[nodiscard]] const ScriptPlayer& player() const { return player_; }

 private:
  ScriptRunConfig config_;
  ScriptPlayer player_;
  std::int64_t start_us_;
  bool started_ = false;
  bool failed_to_start_ = false;
};

}  // namespace fogbot::console
