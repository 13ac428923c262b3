#pragma once
// What the server's pure parts decide to send. The adapter (ServerNode) owns one Outbox, hands it to
// every call, sends what it holds and clears it. It is reused, so that once its vectors have grown to
// their working size, relaying a datagram allocates nothing.
#include <cstdint>
#include <string>
#include <vector>

#include "protocol/messages.hpp"

namespace fogbot::server {

/// One datagram to send: to which peer, and what.
struct Outgoing {
  std::uint32_t peer_id = 0;
  protocol::Message message;
  bool operator==(const Outgoing&) const = default;
};

/// The datagrams, log lines and forgotten peers one event produced, in the order they were decided.
struct Outbox {
  std::vector<Outgoing> messages;
  /// Lines for the program's log, on rare events only (a session opened, a pickup phase changed).
  std::vector<std::string> log;
  /// Peers whose sessions ended: the adapter forgets their addresses (after sending `messages`).
  std::vector<std::uint32_t> forgotten;

  void send(std::uint32_t peer_id, protocol::Message message) {
    messages.push_back(Outgoing{peer_id, std::move(message)});
  }
  void clear() {
    messages.clear();
    log.clear();
    forgotten.clear();
  }
};

}  // namespace fogbot::server
