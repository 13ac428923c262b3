#pragma once
// The client side of a session with the server, shared by the edge and the console: say hello until
// the server accepts, ping it for the clock offset and the round trip, and count the session gone
// after a silence (a restarted server knows nothing of us and answers nothing, pings included), then
// say hello again. Pure: every time is an argument, and tick() says what is due.
#include <cstdint>
#include <optional>

#include "protocol/clock_sync.hpp"
#include "protocol/messages.hpp"

namespace fogbot::protocol {

struct SessionKeeperConfig {
  std::int64_t hello_period_us = 500'000;  // hellos while not registered
  std::int64_t ping_period_us = 250'000;   // pings, registered or not (a pong proves the path)
  std::int64_t silence_us = 1'000'000;     // nothing from the server this long: the session is gone
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

class SessionKeeper {
 public:
  /// What changed with an input or a tick.
  enum class Change : std::uint8_t {
    none,
    accepted,     // the server accepted our hello
    refused,      // the server refused it (HelloAck's result says why); hellos go on
    went_silent,  // silence_us without a datagram: not registered any more, hellos start again
    heard_again,  // the first datagram after a silence
  };
  /// What tick() asks the caller to send, and what changed.
  struct Due {
    std::optional<Hello> hello;
    std::optional<Ping> ping;
    Change change = Change::none;
  };

  /// `hello` is what is said each time. The first hello and ping are due at once. Validates.
  SessionKeeper(const SessionKeeperConfig& config, Hello hello, std::int64_t now_us);

  /// Any authenticated datagram from the server.
  Change on_datagram(std::int64_t now_us);
  /// The server's answer to a hello (also a datagram: call on_datagram first).
  Change on_hello_ack(const HelloAck& ack);
  /// A pong for one of our pings, with its header's send time. Returns whether the clock took it.
  bool on_pong(const Pong& pong, std::int64_t pong_send_time_us, std::int64_t now_us);
  /// Call at the program's tick.
  Due tick(std::int64_t now_us);
  /// Forgets the registration (hellos start at the next tick), e.g. for a new server.
  void reset(std::int64_t now_us);
  /// Another relay node from now on (docs/fleet.md): `hello` is what is said to it; the registration
  /// and the clock sync start over (the new node may run on another machine's clock); hellos and a
  /// ping are due at once; and its first datagram counts as heard again (Change::heard_again), as
  /// after a silence. While it has not answered, no silence is reported again: RelayRotation decides
  /// when to give up on it.
  void move_to(Hello hello, std::int64_t now_us);

  [[nodiscard]] bool registered() const { return registered_; }
  /// Heard within silence_us (as of the last tick).
  [[nodiscard]] bool hearing() const { return hearing_; }
  [[nodiscard]] std::optional<HelloResult> last_result() const { return last_result_; }
  [[nodiscard]] std::uint32_t last_ping_id() const { return ping_id_; }
  [[nodiscard]] std::int64_t last_heard_us() const { return last_heard_us_; }
  [[nodiscard]] const ClockSync& clock() const { return clock_; }
  [[nodiscard]] const SessionKeeperConfig& config() const { return config_; }

 private:
  SessionKeeperConfig config_;
  Hello hello_;
  ClockSync clock_;
  bool registered_ = false;
  bool hearing_ = true;  // a new session has not been silent yet
  std::optional<HelloResult> last_result_;
  std::int64_t last_heard_us_;
  std::int64_t next_hello_us_;
  std::int64_t next_ping_us_;
  std::uint32_t ping_id_ = 0;
};

}  // namespace fogbot::protocol
