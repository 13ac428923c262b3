// The stop bench's yardsticks on a hand-made packet-fate sequence, and its replay of fates through the
// core against the run that recorded them.

#include "bench/stop_latency_oracle.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <vector>

#include "bench/stop_latency_sim.hpp"

namespace fogbot::bench {
namespace {

// One 1 s hold of a 50 Hz teleop source: seq n is sent at s(n) = 1 ms + 20 ms (n - 1), n = 1..50,
// released at 1001 ms. Every packet arrives 3 ms after its send time except: seq 10 is lost, seqs 20
// and 21 are lost, seq 30 arrives after 15 ms, and an old copy of seq 19 arrives 40 ms after s(19),
// in the middle of the 20-21 gap.
int64_t sent_us(uint64_t seq) { return 1000 + 20000 * static_cast<int64_t>(seq - 1); }

RunResult hand_made_run() {
  HoldFates hold;
  hold.start_us = 1000;
  hold.release_us = 1001000;
  for (uint64_t seq = 1; seq <= 50; ++seq) {
    if (seq == 10 || seq == 20 || seq == 21) continue;
    hold.arrivals.push_back(Arrival{seq, sent_us(seq), sent_us(seq) + (seq == 30 ? 15000 : 3000)});
    if (seq == 19) hold.arrivals.push_back(Arrival{19, sent_us(19), sent_us(19) + 40000});
  }
  std::stable_sort(hold.arrivals.begin(), hold.arrivals.end(),
                   [](const Arrival& a, const Arrival& b) { return a.arrival_us < b.arrival_us; });
  RunResult run;
  run.held_s = 1.0;
  run.fates.push_back(hold);
  return run;
}

// Budget 1e-3 per held second over 1 held second: no false stop allowed, so each window is the
// largest requirement of its kind.
//  * send time (arrival of the next newer seq - send time of the newest so far): after the lost seq
//    10, a(11) - s(9) = 40 + 3 = 43 ms; after the lost 20 and 21, a(22) - s(19) = 60 + 3 = 63 ms; the
//    late seq 30, a(30) - s(29) = 20 + 15 = 35 ms; the rest 23 ms; release - s(50) = 20 ms. W = 63 ms.
//  * fresh arrivals (newer seq's arrival - previous newer seq's arrival): a(22) - a(19) = 60 ms.
//  * all arrivals (any copy): a(9) -> a(11) = 40 ms; a(19) -> old copy of 19 = 37 ms, then 23 ms to
//    a(22). W = 40 ms: the old copy splits the 60 ms gap.
TEST(StopLatencyOracle, WindowsOfAHandMadeFateSequence) {
  const RunResult run = hand_made_run();
  const Oracles o = oracles(run, 1e-3);
  EXPECT_EQ(o.allowed_false_stops, 0U);
  EXPECT_DOUBLE_EQ(o.send_time.window_ms, 63.0);
  EXPECT_DOUBLE_EQ(o.fresh_arrivals.window_ms, 60.0);
  EXPECT_DOUBLE_EQ(o.all_arrivals.window_ms, 40.0);
  // In continuous time the send-time deadline is s(50) + 63 = 1044 ms, 60 ms after a(50) = 984 ms.
  EXPECT_DOUBLE_EQ(o.send_time.detect_fresh_median_ms, 60.0);
  EXPECT_DOUBLE_EQ(o.send_time.release_median_ms, 43.0);
}

RunSpec teleop_spec() {
  RunSpec spec;
  spec.profile = "lan";
  spec.edge.mode = edge::LivenessMode::adaptive;  // through_core() sets the fixed mode itself
  return spec;
}

// Through the core the send-time window (63 ms + 1 us) ends at s(50) + 63.001 = 1044.001 ms; the
// first tick at or after it is 1045 ms (ticks every 5 ms from 0), where the ramp starts: 61 ms after
// a(50) (one tick's rounding over the continuous 60 ms), 44 ms after the release. No false stop: the
// tightest requirement, a(22) = s(19) + 63 ms, comes 1 us before its deadline.
TEST(StopLatencyOracle, TheSendTimeWindowThroughTheCorePaysTheTick) {
  const RunResult run = hand_made_run();
  const std::vector<RunResult> core = through_core(teleop_spec(), {&run}, 63.0, CoreDeadline::from_send_time);
  ASSERT_EQ(core.size(), 1U);
  EXPECT_EQ(core[0].false_stops, 0U);
  EXPECT_DOUBLE_EQ(core[0].held_s, 1.0);
  ASSERT_EQ(core[0].detect_fresh_ms.size(), 1U);
  EXPECT_NEAR(core[0].detect_fresh_ms[0], 61.0, 1e-9);
  EXPECT_NEAR(core[0].ramp_start_ms[0], 44.0, 1e-9);
  // 1 us less and the 63 ms requirement is a false stop: deadline s(19) + 62.999 ms = 423.999 ms,
  // the tick at 425 ms finds it expired (a(22) arrived at 424 ms, after it).
  const std::vector<RunResult> shorter = through_core(teleop_spec(), {&run}, 62.998, CoreDeadline::from_send_time);
  EXPECT_EQ(shorter[0].false_stops, 1U);
}

// The all-arrivals bound's 40 ms window is not reachable by the core: the old copy of seq 19 is
// refused (a duplicate never extends the window), so the 60 ms gap between a(19) and a(22) expires
// the window at a(19) + 40.001 ms = 404.001 ms (tick 405 ms): one false stop the bound does not see.
// The fresh-arrivals window (60 ms) has none.
TEST(StopLatencyOracle, TheCoreRefusesTheOldCopiesTheAllArrivalsBoundCounts) {
  const RunResult run = hand_made_run();
  EXPECT_EQ(through_core(teleop_spec(), {&run}, 40.0, CoreDeadline::from_fresh_arrival)[0].false_stops, 1U);
  const RunResult fresh = through_core(teleop_spec(), {&run}, 60.0, CoreDeadline::from_fresh_arrival)[0];
  EXPECT_EQ(fresh.false_stops, 0U);
  // a(50) + 60.001 ms = 1044.001 ms: the tick at 1045 ms, 61 ms after a(50).
  EXPECT_NEAR(fresh.detect_fresh_ms[0], 61.0, 1e-9);
}

// Replaying a run's fates with that run's edge gives that run's measurements, hold for hold: the
// replay is the same experiment as the run, so a window replayed through the core is measured as the
// adaptive mode is.
TEST(StopLatencyOracle, ReplayingARunsFatesReproducesTheRun) {
  for (const char* profile : {"wifi", "lte-bad"}) {
    RunSpec spec = teleop_spec();
    spec.profile = profile;
    spec.holds = 60;
    spec.seed = 7;
    const RunResult recorded = run(spec);
    const RunResult replayed = replay(spec, recorded.fates);
    EXPECT_EQ(replayed.detect_fresh_ms, recorded.detect_fresh_ms) << profile;
    EXPECT_EQ(replayed.ramp_start_ms, recorded.ramp_start_ms) << profile;
    EXPECT_EQ(replayed.false_stops, recorded.false_stops) << profile;
    EXPECT_EQ(replayed.false_stop_at_s, recorded.false_stop_at_s) << profile;
    EXPECT_DOUBLE_EQ(replayed.held_s, recorded.held_s) << profile;
    EXPECT_EQ(replayed.status.received, recorded.status.received) << profile;
    EXPECT_EQ(replayed.holds_measured, 60U) << profile;
  }
}

}  // namespace
}  // namespace fogbot::bench
