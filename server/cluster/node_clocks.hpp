#pragma once
// The clock offsets between this relay node and every other node of the fleet, from ping/pong on
// the subjects `<prefix>.node.<N>` (docs/fleet.md): one protocol::ClockSync per peer. A robot's node
// maps an operator's origin time, which the operator's node wrote in its own clock, into its own
// clock with this offset; a node that resumes a pickup moves the checkpoint's times by the writer's
// offset. An offset stays known after its node falls silent (the dead node's last offset is the one
// a checkpoint needs); it starts again from nothing when a node's clock jumps (the node restarted
// on another clock), so that no command is ever mapped with another clock's offset.
//
// The peers are the nodes of the key directory (every key file of role `server` but this node's):
// the fleet's membership is NATS's, its trust the keys'. Pure: time is an argument.
#include <cstdint>
#include <map>
#include <optional>
#include <vector>

#include "protocol/clock_sync.hpp"
#include "protocol/messages.hpp"

namespace fogbot::server::cluster {

/// A ping to send to one peer node.
struct NodePing {
  std::uint32_t node_id = 0;
  protocol::Ping ping;
};

class NodeClocks {
 public:
  /// A sample whose offset differs from the estimate by more than this restarts that node's clock.
  static constexpr std::int64_t kClockJumpUs = 1'000'000;

  /// Throws std::invalid_argument for a ping period <= 0 or own_node 0 (own_node is left out of
  /// `peers`).
  NodeClocks(std::uint32_t own_node, const std::vector<std::uint32_t>& peers, std::int64_t ping_period_us);

  /// Every peer's ping once a period (the first at the first call).
  void on_tick(std::int64_t now_us, std::vector<NodePing>& out);
  /// The answer to a peer's ping (its header's send time is t0; now_us is t1 and t2).
  [[nodiscard]] protocol::Pong answer(const protocol::Ping& ping, std::int64_t ping_send_time_us, std::int64_t now_us) const;
  /// A peer's pong to one of our pings (pong_send_time_us: its header's time, t2). Ignored from a
  /// node that is not a peer. Returns whether the sample was used.
  bool on_pong(std::uint32_t node_id, const protocol::Pong& pong, std::int64_t pong_send_time_us, std::int64_t now_us);
  /// Any message of a peer: when it was last heard.
  void heard(std::uint32_t node_id, std::int64_t now_us);

  /// The clock of a peer (never synced: ClockSync::valid() is false); nullptr for a node that is
  /// not a peer.
  [[nodiscard]] const protocol::ClockSync* clock(std::uint32_t node_id) const;
  /// The peer's clock minus ours, when known.
  [[nodiscard]] std::optional<std::int64_t> offset_us(std::uint32_t node_id) const;
  /// When a peer was last heard (nothing: never).
  [[nodiscard]] std::optional<std::int64_t> last_heard_us(std::uint32_t node_id) const;
  [[nodiscard]] bool is_peer(std::uint32_t node_id) const { return peers_.contains(node_id); }
  [[nodiscard]] std::uint64_t clock_restarts() const { return clock_restarts_; }
  [[nodiscard]] std::size_t peers() const { return peers_.size(); }

 private:
  struct Peer {
    protocol::ClockSync clock;
    std::optional<std::int64_t> last_heard_us;
  };
  std::int64_t period_us_;
  std::map<std::uint32_t, Peer> peers_;
  std::optional<std::int64_t> next_ping_us_;
  std::uint32_t ping_id_ = 0;
  std::uint64_t clock_restarts_ = 0;
};

}  // namespace fogbot::server::cluster
