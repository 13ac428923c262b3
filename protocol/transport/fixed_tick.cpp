#include "protocol/transport/fixed_tick.hpp"

#include <algorithm>
#include <chrono>

namespace fogbot::transport {

FixedTick::FixedTick(asio::io_context& io, std::int64_t period_us, Callback on_tick)
    : timer_(io), schedule_(period_us, now_us()), on_tick_(std::move(on_tick)) {
  arm();
}

FixedTick::~FixedTick() {
  *alive_ = false;
  stop();
}

void FixedTick::stop() {
  stopped_ = true;
  timer_.cancel();
}

void FixedTick::arm() {
  if (stopped_) return;
  timer_.expires_after(std::chrono::microseconds(std::max<std::int64_t>(0, schedule_.next_us() - now_us())));
  timer_.async_wait([this, alive = alive_](boost::system::error_code ec) {
    if (!*alive || ec || stopped_) return;
    const std::int64_t t = now_us();
    schedule_.on_tick(t);
    on_tick_(t);
    arm();
  });
}

}  // namespace fogbot::transport
