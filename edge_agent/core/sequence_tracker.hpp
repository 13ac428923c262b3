#pragma once
// Classifies one source's sequence numbers as fresh, duplicated or reordered, and counts gaps as lost.
// A 64-packet bitmap behind the newest seq (the IPsec/DTLS anti-replay window) tells a repeated seq
// from a late one, so a late packet that fills a gap takes its loss back. When a slot leaves the
// bitmap its fate is final; runs of missing slots leaving it are the true loss bursts (reordering,
// which only looks like loss for a while, never reaches these counters).

#include <cstdint>

namespace fogbot::edge {

/// What a sequence number is, relative to the ones already seen.
enum class SeqVerdict : uint8_t {
  fresh,       ///< newer than every seq seen: the only kind that may be applied
  duplicated,  ///< seen before
  reordered,   ///< older than the newest, not seen before (or too old to tell)
};

class SequenceTracker {
 public:
  static constexpr uint64_t kWindow = 64;

  /// Runs of more than max_burst missing slots are outages, not bursts: they are left out of the
  /// resolved counters (as the estimator leaves inter-arrivals across them out).
  explicit SequenceTracker(uint64_t max_burst = 16) : max_burst_(max_burst) {}

  /// Changes the longest run that still counts as a burst (for the runs that end from now on).
  void set_max_burst(uint64_t max_burst) { max_burst_ = max_burst; }

  /// Classifies seq and records it. When `count` is false the counters are left alone (used for the
  /// redundant copies of a stop, which are deliberate and share one seq).
  SeqVerdict record(uint64_t seq, bool count = true);

  /// Whether any seq was recorded, and the newest one.
  bool has_newest() const { return has_newest_; }
  uint64_t newest() const { return newest_; }
  /// Distance of the latest fresh seq from the one before it (0 after the first).
  uint64_t last_gap() const { return last_gap_; }

  uint64_t lost() const { return lost_; }
  uint64_t reordered() const { return reordered_; }
  uint64_t duplicated() const { return duplicated_; }

  /// Cumulative counters of slots whose fate is final (they left the bitmap): slots, loss bursts
  /// among them, and the slots lost in those bursts.
  uint64_t resolved_slots() const { return resolved_slots_; }
  uint64_t resolved_bursts() const { return resolved_bursts_; }
  uint64_t resolved_burst_losses() const { return resolved_losses_; }

 private:
  void shift(uint64_t gap);
  void resolve_slot(bool received);
  void end_run();

  uint64_t max_burst_;
  bool has_newest_ = false;
  uint64_t valid_bits_ = 0;  // bits of the bitmap that stand for real slots (not before the first)
  uint64_t run_ = 0;         // missing slots leaving the bitmap in a row
  uint64_t resolved_slots_ = 0;
  uint64_t resolved_bursts_ = 0;
  uint64_t resolved_losses_ = 0;
  uint64_t newest_ = 0;
  uint64_t seen_ = 0;  // bit i: newest_ - i was seen
  uint64_t last_gap_ = 0;
  uint64_t lost_ = 0;
  uint64_t reordered_ = 0;
  uint64_t duplicated_ = 0;
};

}  // namespace fogbot::edge
