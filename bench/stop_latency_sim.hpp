#pragma once
// The virtual-time rig of fogbot-bench-stop-latency: an operator holds a drive key for seeded random
// durations and releases (with 3 stop copies, or in silence); every packet goes through the netsim
// impairment model; the CommandUnit is ticked at 200 Hz. The packet fates depend only on the seed
// and the send sequence, never on the edge, so runs that differ only in the edge's configuration are
// paired (they see the same fates).

#include <cstdint>
#include <string>
#include <vector>

#include "edge_agent/core/command_unit.hpp"

namespace fogbot::bench {

inline constexpr int64_t kTickUs = 5000;

/// One run: the link, the sender, the operator's pattern and the edge's configuration.
struct RunSpec {
  std::string profile;  ///< a netsim preset or spec ("lte", "lte,loss=0")
  edge::EdgeConfig edge;
  bool explicit_stop = false;
  edge::Source source = edge::Source::teleop;
  int64_t period_us = 20000;       ///< sender period
  int64_t sender_jitter_us = 0;    ///< uniform +- on each send instant (the IBVS cadence varies)
  double hold_min_s = 0.3;
  double hold_max_s = 4.0;
  int holds = 1500;
  uint64_t seed = 1;
  std::size_t packet_bytes = 118;  ///< on the wire (only a rate-limited profile looks at it)
};

/// One delivered copy of a drive packet.
struct Arrival {
  uint64_t seq = 0;
  int64_t sent_us = 0;
  int64_t arrival_us = 0;
};

/// The fates of one hold's drive packets: every copy that arrived, in arrival order.
struct HoldFates {
  int64_t start_us = 0;  ///< the hold's first send
  int64_t release_us = 0;
  std::vector<Arrival> arrivals;
};

/// What a run measured. Latencies in milliseconds.
struct RunResult {
  std::vector<double> ramp_start_ms;      ///< release -> ramp start
  std::vector<double> zero_ms;            ///< release -> zero velocity
  std::vector<double> edge_reaction_ms;   ///< first surviving stop copy's arrival -> ramp start
  std::vector<double> detect_ms;          ///< last arrival of any drive copy -> ramp start
  std::vector<double> detect_fresh_ms;    ///< last arrival of a new drive (newest seq) -> ramp start
  std::vector<double> false_stop_at_s;    ///< held time at which each false stop happened
  uint64_t false_stops = 0;
  double held_s = 0.0;
  uint64_t all_stop_copies_lost = 0;
  uint64_t holds_measured = 0;
  std::vector<HoldFates> fates;           ///< for the oracles (no-stop runs only)
  edge::SourceStatus status{};
};

/// Runs one spec. Deterministic for a given spec.
RunResult run(const RunSpec& spec);

/// Replays recorded packet fates (a no-stop run's, in its timeline) through a new CommandUnit with
/// spec.edge, ticked at 200 Hz as run() ticks it, measuring the same way: replaying a run's fates with
/// that run's edge gives that run's result. Only spec.edge and spec.source are read. This is how a
/// window found on the fates (an oracle's) is run through the core: it pays the tick and the core's
/// refusal of stale and old copies.
RunResult replay(const RunSpec& spec, const std::vector<HoldFates>& fates);

/// Cold start: a new CommandUnit and one continuous hold of `drive_s` seconds.
struct ColdStart {
  std::vector<double> at_s;       ///< time since the first send, at each accepted packet
  std::vector<double> window_ms;  ///< the source's window (SourceStatus::window_us) then
  std::vector<double> false_stop_at_s;
};
ColdStart cold_start(const RunSpec& spec, double drive_s);

}  // namespace fogbot::bench
