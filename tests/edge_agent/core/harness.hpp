#pragma once
// Test helpers: a fake network that delivers scripted packets at given edge times, interleaved with
// 200 Hz ticks of a CommandUnit. Time is a plain int64 (microseconds); nothing sleeps.

#include <algorithm>
#include <cstdint>
#include <functional>
#include <vector>

#include "edge_agent/core/command_unit.hpp"

namespace fogbot::edge::test {

inline DriveCommand drive(Source source, uint64_t seq, int64_t sent_us, float linear_mps,
                          bool deadman = true, uint16_t ttl_ms = 1000) {
  DriveCommand command;
  command.source = source;
  command.seq = seq;
  command.sent_us = sent_us;
  command.linear_mps = linear_mps;
  command.deadman = deadman;
  command.ttl_ms = ttl_ms;
  return command;
}

/// A packet (drive or stop) and the edge time at which it arrives.
struct Delivery {
  int64_t arrival_us = 0;
  bool is_stop = false;
  DriveCommand command{};
};

/// Collected per-tick results of a replay.
struct Trace {
  std::vector<int64_t> tick_us;
  std::vector<TickOutput> outputs;
  std::vector<EventRecord> events;

  int count(EdgeEvent kind) const {
    return static_cast<int>(std::count_if(events.begin(), events.end(),
                                          [kind](const EventRecord& e) { return e.kind == kind; }));
  }
};

/// Runs ticks every tick_us from start_us up to end_us inclusive; before each tick, delivers every
/// packet whose arrival time is at or before it (in arrival order, stable for equal times).
inline Trace replay(CommandUnit& unit, std::vector<Delivery> deliveries, int64_t start_us, int64_t end_us,
                    const std::function<void(int64_t)>& before_tick = {}) {
  std::stable_sort(deliveries.begin(), deliveries.end(),
                   [](const Delivery& a, const Delivery& b) { return a.arrival_us < b.arrival_us; });
  Trace trace;
  std::size_t next = 0;
  const int64_t tick_us = unit.config().tick_us;
  for (int64_t now = start_us; now <= end_us; now += tick_us) {
    while (next < deliveries.size() && deliveries[next].arrival_us <= now) {
      const Delivery& d = deliveries[next++];
      if (d.is_stop) {
        unit.on_stop(d.command.source, d.command.seq, d.arrival_us);
      } else {
        unit.on_drive(d.command, d.arrival_us);
      }
    }
    if (before_tick) before_tick(now);
    TickOutput out = unit.tick(now);
    for (std::size_t i = 0; i < out.event_count; ++i) trace.events.push_back(out.events[i]);
    trace.tick_us.push_back(now);
    trace.outputs.push_back(out);
  }
  return trace;
}

}  // namespace fogbot::edge::test
