#pragma once
// A Relay driven by hand, for the relay and hand-over tests: two robots (10, 11), three operators
// (100 and 101 for robot 10, 102 for robot 11), clock sync by hand-made pongs, injected time.
#include <string>
#include <variant>
#include <vector>

#include "server/relay.hpp"

namespace fogbot::server::testing {

inline constexpr std::uint32_t kRobot = 10, kOtherRobot = 11;
inline constexpr std::uint32_t kOperator = 100, kSecondOperator = 101, kOtherOperator = 102;

inline const protocol::Keyring& test_keys() {
  static const protocol::Keyring ring = [] {
    protocol::Keyring k;
    for (std::uint32_t id : {kRobot, kOtherRobot}) k.add(id, protocol::PeerRole::robot, protocol::generate_key());
    for (std::uint32_t id : {kOperator, kSecondOperator, kOtherOperator}) {
      k.add(id, protocol::PeerRole::operator_console, protocol::generate_key());
    }
    return k;
  }();
  return ring;
}

inline protocol::Packet packet(std::uint32_t from, protocol::Message message, std::int64_t send_time_us = 0) {
  protocol::Packet p;
  p.header.type = protocol::type_of(message);
  p.header.sender_id = from;
  p.header.send_time_us = send_time_us;
  p.message = std::move(message);
  return p;
}

template <typename M>
std::vector<M> all_of(const std::vector<Outgoing>& messages, std::uint32_t to) {
  std::vector<M> out;
  for (const auto& o : messages) {
    if (const auto* m = std::get_if<M>(&o.message); m != nullptr && o.peer_id == to) out.push_back(*m);
  }
  return out;
}

struct RelayRig {
  explicit RelayRig(AccessList acl = AccessList{}, RelayConfig config = RelayConfig{})
      : relay(config, test_keys(), std::move(acl)) {}

  protocol::HelloResult hello(std::uint32_t id, protocol::PeerRole role, std::uint32_t robot_id = 0) {
    relay.on_hello(id, protocol::Hello{role, robot_id, "test"}, PeerAddress{"127.0.0.1:" + std::to_string(id)}, now,
                   out);
    const auto ack = std::get<protocol::HelloAck>(out.messages.back().message);
    out.clear();
    return ack.result;
  }
  void robot(std::uint32_t id) { hello(id, protocol::PeerRole::robot); }
  void op(std::uint32_t id, std::uint32_t robot_id) { hello(id, protocol::PeerRole::operator_console, robot_id); }

  /// A pong from `id` whose clock runs offset_us ahead of the server's, with a round trip of rtt_us
  /// split evenly: t0 = now - rtt, t1 = t2 = t0 + rtt / 2 + offset, t3 = now.
  void sync(std::uint32_t id, std::int64_t offset_us, std::int64_t rtt_us = 20'000) {
    const std::int64_t t0 = now - rtt_us, t1 = t0 + rtt_us / 2 + offset_us;
    deliver(id, protocol::Pong{1, t0, t1}, t1);
    out.clear();
  }

  Delivery deliver(std::uint32_t from, protocol::Message message, std::int64_t send_time_us = 0) {
    return relay.on_datagram(packet(from, std::move(message), send_time_us), nullptr, now, out);
  }
  /// What the Outbox holds, leaving it empty.
  std::vector<Outgoing> take() {
    std::vector<Outgoing> sent = out.messages;
    out.clear();
    return sent;
  }

  Relay relay;
  Outbox out;
  std::int64_t now = 10'000'000;
};

}  // namespace fogbot::server::testing
