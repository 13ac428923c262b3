#include "edge_agent/core/sequence_tracker.hpp"

#include <algorithm>
#include <limits>

namespace fogbot::edge {
namespace {

uint64_t saturating_add(uint64_t a, uint64_t b) {
  return a > std::numeric_limits<uint64_t>::max() - b ? std::numeric_limits<uint64_t>::max() : a + b;
}

}  // namespace

void SequenceTracker::end_run() {
  if (run_ > 0 && run_ <= max_burst_) {
    ++resolved_bursts_;
    resolved_losses_ += run_;
    resolved_slots_ += run_;
  }
  run_ = 0;
}

void SequenceTracker::resolve_slot(bool received) {
  if (!received) {
    ++run_;
    return;
  }
  end_run();
  ++resolved_slots_;
}

// Shifts the bitmap by gap slots; the slots pushed out of it, oldest first, are resolved.
void SequenceTracker::shift(uint64_t gap) {
  const uint64_t exiting = std::min(gap, kWindow);
  for (uint64_t i = 0; i < exiting; ++i) {
    const uint64_t bit = kWindow - 1 - i;
    if (bit < valid_bits_) resolve_slot(((seen_ >> bit) & 1U) != 0);
  }
  if (gap > kWindow) {
    // Slots that were never inside the bitmap: all missing. Saturate so a wild seq cannot overflow.
    run_ = saturating_add(run_, gap - kWindow);
  }
  valid_bits_ = std::min(kWindow, saturating_add(valid_bits_, gap));
  seen_ = gap >= kWindow ? 1 : ((seen_ << gap) | 1U);
}

SeqVerdict SequenceTracker::record(uint64_t seq, bool count) {
  if (!has_newest_) {
    has_newest_ = true;
    newest_ = seq;
    seen_ = 1;
    valid_bits_ = 1;
    last_gap_ = 0;
    return SeqVerdict::fresh;
  }
  if (seq > newest_) {
    const uint64_t gap = seq - newest_;
    if (count) lost_ = saturating_add(lost_, gap - 1);
    shift(gap);
    newest_ = seq;
    last_gap_ = gap;
    return SeqVerdict::fresh;
  }
  const uint64_t age = newest_ - seq;
  if (age < kWindow) {
    const uint64_t bit = uint64_t{1} << age;
    if ((seen_ & bit) != 0) {
      if (count) ++duplicated_;
      return SeqVerdict::duplicated;
    }
    seen_ |= bit;
    if (count) {
      ++reordered_;
      if (lost_ > 0) --lost_;  // it was counted lost when the gap opened
    }
    return SeqVerdict::reordered;
  }
  if (count) ++reordered_;
  return SeqVerdict::reordered;
}

}  // namespace fogbot::edge
