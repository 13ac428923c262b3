#pragma once
// fogbot-scenario's trial runner. A trial builds its fault plan (scenario/fault_plan.hpp), makes its
// folder (trial_folder.hpp), starts the proxies (trial_network.hpp) and the real programs
// (trial_processes.hpp), plays the plan against the clock (with attacks.hpp), and collects what
// happened into a TrialResult (trial_accounting.hpp), judged by evaluate(). See docs/scenario.md.

#include <vector>

#include "scenario/harness_config.hpp"
#include "scenario/report.hpp"

namespace fogbot::scenario {

/// Runs one trial on port slot `slot` (blocking).
TrialResult run_trial(const HarnessConfig& config, int index, int slot);

/// Runs all trials, `jobs` at a time on distinct port slots; results in trial order. After
/// request_stop(), running trials end (failing with "interrupted") and no new one starts; only the
/// trials that ran are returned.
std::vector<TrialResult> run_trials(const HarnessConfig& config);

/// Async-signal-safe: asks running trials to wrap up (SIGINT/SIGTERM handler of fogbot-scenario).
void request_stop();
bool stop_requested();
/// Clears a stop request (tests).
void clear_stop_request();

}  // namespace fogbot::scenario
