#pragma once
// A fixed-rate schedule with absolute deadlines: tick k is due at start + k * period, so a late tick
// does not push every later one back (TigerBeetle's "run at your own pace", not at the events'). After
// a stall of more than `max_behind` periods it resynchronises to now instead of bursting through the
// missed ticks. Pure: the caller passes every time; transport::FixedTick runs it on a timer.
#include <cstdint>

namespace fogbot {

class TickSchedule {
 public:
  /// Throws std::invalid_argument unless period_us > 0 and max_behind >= 1.
  TickSchedule(std::int64_t period_us, std::int64_t start_us, int max_behind = 10);

  /// The deadline of the next tick.
  [[nodiscard]] std::int64_t next_us() const { return next_us_; }
  /// A tick runs at now_us: counts it and its lateness, and moves the deadline on. Returns how late
  /// it ran (microseconds, 0 when early or on time).
  std::int64_t on_tick(std::int64_t now_us);

  [[nodiscard]] std::int64_t period_us() const { return period_us_; }
  [[nodiscard]] std::uint64_t ticks() const { return ticks_; }
  /// Ticks that ran more than half a period after their deadline.
  [[nodiscard]] std::uint64_t late_ticks() const { return late_ticks_; }
  [[nodiscard]] std::uint64_t resyncs() const { return resyncs_; }
  [[nodiscard]] std::int64_t max_late_us() const { return max_late_us_; }

 private:
  std::int64_t period_us_;
  int max_behind_;
  std::int64_t next_us_;
  std::uint64_t ticks_ = 0, late_ticks_ = 0, resyncs_ = 0;
  std::int64_t max_late_us_ = 0;
};

}  // namespace fogbot
