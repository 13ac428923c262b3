#pragma once
// When the server pings each session: every session once a ping period (the pongs feed its clock
// sync and round trip), spread over the service ticks of that period, round robin by id. Not all at
// once: 400 sessions signed and sent in one burst held the network thread for over a millisecond,
// and a relayed command waited behind them. Pure: time is an argument.
#include <cstdint>
#include <map>
#include <optional>

#include "server/outbox.hpp"
#include "server/sessions.hpp"

namespace fogbot::server {

class PingSchedule {
 public:
  /// Throws std::invalid_argument unless period_us > 0.
  explicit PingSchedule(std::int64_t period_us);

  /// A service tick at now_us: the sessions' share of pings since the last tick (sessions * elapsed
  /// / period, at most one round after a stall), each a protocol::Ping to the next session in id
  /// order after the last one pinged. The ping id goes up by one at each new round.
  void on_tick(std::int64_t now_us, const std::map<std::uint32_t, Session>& sessions, Outbox& out);

  [[nodiscard]] std::int64_t period_us() const { return period_us_; }

 private:
  std::int64_t period_us_;
  std::optional<std::int64_t> last_tick_us_;  // the first tick only starts the count
  double credit_ = 0;                         // pings owed, fractional
  std::uint32_t cursor_ = 0;                  // the id pinged last
  std::uint32_t ping_id_ = 0;
};

}  // namespace fogbot::server
