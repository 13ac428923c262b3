#pragma once
// A TickSchedule run on an Asio timer: the one fixed-rate loop of every fogbot program (the edge's
// 200 Hz tick, the console's 50 Hz tick, the server's service and cloud-controller ticks). The
// callback gets the monotonic time the tick runs at.
#include <boost/asio.hpp>

#include <cstdint>
#include <functional>
#include <memory>

#include "common/tick_schedule.hpp"
#include "protocol/transport/endpoint.hpp"

namespace fogbot::transport {

class FixedTick {
 public:
  using Callback = std::function<void(std::int64_t now_us)>;

  /// The first tick is due at once. Throws std::invalid_argument for a period <= 0.
  FixedTick(asio::io_context& io, std::int64_t period_us, Callback on_tick);
  /// Stops: a tick whose expiry is already queued in the io_context (the timer cannot cancel it any
  /// more) finds the tick gone and does nothing.
  ~FixedTick();
  FixedTick(const FixedTick&) = delete;
  FixedTick& operator=(const FixedTick&) = delete;
  /// Cancels the timer: no tick runs after this returns.
  void stop();

  [[nodiscard]] const TickSchedule& schedule() const { return schedule_; }

 private:
  void arm();

  asio::steady_timer timer_;
  TickSchedule schedule_;
  Callback on_tick_;
  bool stopped_ = false;
  // Shared with the pending wait's handler, which may outlive this object.
  std::shared_ptr<bool> alive_ = std::make_shared<bool>(true);
};

}  // namespace fogbot::transport
