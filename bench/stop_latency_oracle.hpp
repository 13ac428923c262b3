#pragma once
// The yardsticks of fogbot-bench-stop-latency: from the packet fates of a no-stop run, the shortest
// window that a detector of each kind could use on those very fates with at most `budget_per_s`
// false stops per held second. They know the fates in advance, so no online detector reaches them;
// they bound what one could do.
//
// * all arrivals (the oracle): a deadline W after every arrival, old copies included;
// * fresh arrivals: W after every arrival of a newer seq (what the edge's fixed mode does, and the
//   only arrivals the edge may let extend motion);
// * send time: W after the send time of the newest seq that arrived (what the adaptive mode does).

#include <vector>

#include "bench/stop_latency_sim.hpp"

namespace fogbot::bench {

/// The oracle of one detector kind.
struct OracleWindow {
  double window_ms = 0.0;  ///< shortest window within the budget
  /// Medians over the holds, had that window been applied (continuous time, no tick): last fresh
  /// arrival -> deadline, and release -> deadline.
  double detect_fresh_median_ms = 0.0;
  double release_median_ms = 0.0;
};

struct Oracles {
  double held_s = 0.0;
  std::size_t allowed_false_stops = 0;  ///< floor(budget * held seconds)
  OracleWindow all_arrivals;
  OracleWindow fresh_arrivals;
  OracleWindow send_time;
  /// False stops (% of held seconds) of an all-arrivals window of 250/4, 250/3 and 250/2 ms.
  std::vector<std::pair<double, double>> all_arrivals_at;
};

Oracles oracles(const RunResult& run, double budget_per_s);
/// The same over several runs pooled (e.g. seeds): the budget applies to their held seconds together,
/// so the window is not set by the few longest gaps of one run.
Oracles oracles(const std::vector<const RunResult*>& runs, double budget_per_s);

}  // namespace fogbot::bench
