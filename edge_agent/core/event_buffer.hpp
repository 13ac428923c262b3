#pragma once
// A fixed-size buffer of the events raised between two ticks (no allocation). Repeats of the same
// event for the same source within one tick are coalesced (a flood of stale packets after an outage
// is one event), and events that do not fit are counted.

#include <array>
#include <cstdint>
#include <optional>

#include "edge_agent/core/types.hpp"

namespace fogbot::edge {

class EventBuffer {
 public:
  void push(EdgeEvent kind, std::optional<Source> source, int64_t at_us);
  /// Moves the buffered events into output and empties the buffer.
  void drain(TickOutput& output);
  std::size_t size() const { return count_; }

 private:
  std::array<EventRecord, kMaxEventsPerTick> events_{};
  std::size_t count_ = 0;
  uint64_t dropped_ = 0;
};

}  // namespace fogbot::edge
