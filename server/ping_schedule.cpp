#include "server/ping_schedule.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::server {

PingSchedule::PingSchedule(std::int64_t period_us) : period_us_(period_us) {
  if (period_us <= 0) throw std::invalid_argument("ping_period_us must be > 0");
}

void PingSchedule::on_tick(std::int64_t now_us, const std::map<std::uint32_t, Session>& sessions, Outbox& out) {
  const auto n = static_cast<double>(sessions.size());
  if (last_tick_us_) {
    const auto elapsed_us = static_cast<double>(std::max<std::int64_t>(0, now_us - *last_tick_us_));
    credit_ = std::min(credit_ + n * elapsed_us / static_cast<double>(period_us_), n);
  }
  last_tick_us_ = now_us;
  for (; credit_ >= 1 && !sessions.empty(); credit_ -= 1) {
    auto it = sessions.upper_bound(cursor_);
    if (it == sessions.end()) {
      it = sessions.begin();
      ++ping_id_;
    }
    cursor_ = it->first;
    out.send(it->first, protocol::Ping{ping_id_});
  }
}

}  // namespace fogbot::server
