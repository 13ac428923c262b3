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
//
// They are computed in continuous time. through_core() runs a window on the same fates through the
// edge's command core (replay()), so that it pays what any edge detector pays: the 5 ms tick, and
// the refusal of old copies (a copy of a seq older than the newest never extends the window). The
// send-time window through the core is the yardstick of the adaptive mode (docs/edge_core.md).

#include <cstdint>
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

/// How a window on the fates is applied in the core (fixed mode): from the send time of the newest
/// seq (the send-time oracle's) or from the arrival of a newer seq (the fresh-arrivals oracle's).
enum class CoreDeadline : uint8_t { from_send_time, from_fresh_arrival };

/// Each run's fates replayed through a CommandUnit of `spec`'s source in fixed mode, with the window
/// one microsecond over window_ms: the core expires a window whose next packet arrives exactly at
/// its deadline, the oracles count only requirements over the window, so both then count the same.
std::vector<RunResult> through_core(const RunSpec& spec, const std::vector<const RunResult*>& runs, double window_ms,
                                    CoreDeadline deadline);

}  // namespace fogbot::bench
