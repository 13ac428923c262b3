#include "edge_agent/core/event_buffer.hpp"

namespace fogbot::edge {

void EventBuffer::push(EdgeEvent kind, std::optional<Source> source, int64_t at_us) {
  for (std::size_t i = 0; i < count_; ++i) {
    if (events_[i].kind == kind && events_[i].source == source) return;
  }
  if (count_ == events_.size()) {
    ++dropped_;
    return;
  }
  events_[count_++] = EventRecord{kind, source, at_us};
}

void EventBuffer::drain(TickOutput& output) {
  output.events = events_;
  output.event_count = count_;
  output.events_dropped = dropped_;
  count_ = 0;
  dropped_ = 0;
}

}  // namespace fogbot::edge
