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

/// Which way a message to the fleet goes (docs/fleet.md, "Subjects").
enum class ClusterRoute : std::uint8_t {
  down,  // an operator's command for a robot attached to another node: <prefix>.robot.<R>.down
  up,    // a robot's traffic for operators on other nodes: <prefix>.robot.<R>.up
};

/// One message for the fleet: about which robot, from which operator (down; 0 up), and what.
struct ClusterOutgoing {
  ClusterRoute route = ClusterRoute::down;
  std::uint32_t robot_id = 0;
  std::uint32_t peer_id = 0;
  protocol::Message message;
};

/// The datagrams, log lines and forgotten peers one event produced, in the order they were decided.
struct Outbox {
  std::vector<Outgoing> messages;
  /// Messages for other relay nodes; only a relay in cluster mode (RelayConfig::cluster) adds any.
  std::vector<ClusterOutgoing> cluster;
  /// Lines for the program's log, on rare events only (a session opened, a pickup phase changed).
  std::vector<std::string> log;
  /// Peers whose sessions ended: the adapter forgets their addresses (after sending `messages`).
  std::vector<std::uint32_t> forgotten;

  void send(std::uint32_t peer_id, protocol::Message message) {
    messages.push_back(Outgoing{peer_id, std::move(message)});
  }
  void clear() {
    messages.clear();
    cluster.clear();
    log.clear();
    forgotten.clear();
  }
};

}  // namespace fogbot::server
