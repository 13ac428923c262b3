#include "common/tick_schedule.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot {

TickSchedule::TickSchedule(std::int64_t period_us, std::int64_t start_us, int max_behind)
    : period_us_(period_us), max_behind_(max_behind), next_us_(start_us) {
  if (period_us <= 0) throw std::invalid_argument("tick period must be positive");
  if (max_behind < 1) throw std::invalid_argument("tick max_behind must be >= 1");
}

std::int64_t TickSchedule::on_tick(std::int64_t now_us) {
  const std::int64_t late = std::max<std::int64_t>(0, now_us - next_us_);
  ++ticks_;
  if (2 * late > period_us_) ++late_ticks_;
  max_late_us_ = std::max(max_late_us_, late);
  next_us_ += period_us_;
  if (now_us - next_us_ > max_behind_ * period_us_) {
    next_us_ = now_us + period_us_;
    ++resyncs_;
  }
  return late;
}

}  // namespace fogbot
