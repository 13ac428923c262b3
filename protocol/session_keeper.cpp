#include "protocol/session_keeper.hpp"

#include <stdexcept>

namespace fogbot::protocol {

void SessionKeeperConfig::validate() const {
  if (hello_period_us <= 0) throw std::invalid_argument("session hello period must be positive");
  if (ping_period_us <= 0) throw std::invalid_argument("session ping period must be positive");
  if (silence_us < 2 * ping_period_us) {
    throw std::invalid_argument("session silence must be at least two ping periods (one lost pong is no silence)");
  }
}

SessionKeeper::SessionKeeper(const SessionKeeperConfig& config, Hello hello, std::int64_t now_us)
    : config_(config), hello_(std::move(hello)), last_heard_us_(now_us), next_hello_us_(now_us), next_ping_us_(now_us) {
  config_.validate();
}

SessionKeeper::Change SessionKeeper::on_datagram(std::int64_t now_us) {
  last_heard_us_ = now_us;
  if (hearing_) return Change::none;
  hearing_ = true;
  return Change::heard_again;
}

SessionKeeper::Change SessionKeeper::on_hello_ack(const HelloAck& ack) {
  last_result_ = ack.result;
  const bool accepted = ack.result == HelloResult::accepted;
  if (accepted == registered_) return Change::none;
  registered_ = accepted;
  return accepted ? Change::accepted : Change::refused;
}

bool SessionKeeper::on_pong(const Pong& pong, std::int64_t pong_send_time_us, std::int64_t now_us) {
  return clock_.add(pong.ping_send_time_us, pong.ping_recv_time_us, pong_send_time_us, now_us);
}

SessionKeeper::Due SessionKeeper::tick(std::int64_t now_us) {
  Due due;
  if (hearing_ && now_us - last_heard_us_ > config_.silence_us) {
    hearing_ = false;
    registered_ = false;
    next_hello_us_ = now_us;
    due.change = Change::went_silent;
  }
  if (!registered_ && now_us >= next_hello_us_) {
    next_hello_us_ = now_us + config_.hello_period_us;
    due.hello = hello_;
  }
  if (now_us >= next_ping_us_) {
    next_ping_us_ = now_us + config_.ping_period_us;
    due.ping = Ping{++ping_id_};
  }
  return due;
}

void SessionKeeper::reset(std::int64_t now_us) {
  registered_ = false;
  next_hello_us_ = now_us;
}

void SessionKeeper::move_to(Hello hello, std::int64_t now_us) {
  hello_ = std::move(hello);
  clock_ = ClockSync{};
  registered_ = false;
  hearing_ = false;
  last_result_.reset();
  last_heard_us_ = now_us;
  next_hello_us_ = now_us;
  next_ping_us_ = now_us;
}

}  // namespace fogbot::protocol
