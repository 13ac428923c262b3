#pragma once
// The clock and the log of one trial: seconds since the trial started, and one line per event on
// stderr ("fogbot-scenario: trial 3 t=12.5s: ..."), whole lines even when trials run in parallel.

#include <chrono>
#include <string>

namespace fogbot::scenario {

class TrialLog {
 public:
  /// `verbose` false: lines are dropped (the clock still runs).
  TrialLog(int trial_index, bool verbose);

  /// Starts the trial's clock again: times count from here.
  void restart_clock();
  /// Seconds since the clock started.
  double elapsed_s() const;

  /// Writes one line with the trial index and the time.
  void line(const std::string& message) const;

 private:
  int trial_index_;
  bool verbose_;
  std::chrono::steady_clock::time_point started_;
};

}  // namespace fogbot::scenario
