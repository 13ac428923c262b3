#pragma once
// The routes of robots and operators on different relay nodes (docs/fleet.md, "Subjects"):
// - on a robot's node: which envelopes of `<prefix>.robot.<R>.down` may act (the robot is attached
//   here; operators' commands only), and which remote operators are watching each robot (they ask,
//   with an operator Hello envelope once a second or by any command), so that the robot's traffic is
//   published on `<prefix>.robot.<R>.up` while someone listens, and a remote operator that falls
//   silent counts as gone;
// - on an operator's node: which node's `up` traffic reaches the operators (only the robot's
//   recorded node's: a cut-off node that has not yet learnt of a move is not shown), and the
//   Hellos that announce its operators to their robots' nodes;
// - on both: the subscriptions a node should hold, and the change from those it holds.
// The commands themselves are judged by the Relay (Relay::on_remote_command): origin times mapped
// with the node clock, unsynced drives dropped. Pure: time is an argument.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <set>
#include <utility>
#include <vector>

#include "protocol/messages.hpp"
#include "server/cluster/cluster_config.hpp"

namespace fogbot::server::cluster {

/// What became of an envelope on a robot's `down` subject.
enum class DownVerdict : std::uint8_t {
  command,       // an operator's command for a robot attached here: to the Relay
  interest,      // an operator's Hello: it watches the robot (nothing to relay)
  not_attached,  // the robot is not attached here: ignored (a node never acts for a robot elsewhere)
  not_a_command, // a message type operators do not send: ignored
};
inline constexpr std::size_t kDownVerdicts = 4;
const char* to_string(DownVerdict verdict);

/// One subscription a node holds.
struct Subscription {
  SubjectKind kind = SubjectKind::robot_down;
  std::uint32_t id = 0;  // the robot (robot_down, robot_up) or the node (node); 0 for the health wildcard
  auto operator<=>(const Subscription&) const = default;
};

struct SubscriptionChange {
  std::vector<Subscription> subscribe, unsubscribe;
};

/// The subscriptions to start and end to get from `held` to `wanted`.
SubscriptionChange diff_subscriptions(const std::set<Subscription>& held, const std::set<Subscription>& wanted);

/// A remote operator watching a robot attached here.
struct RemoteOperator {
  std::uint32_t robot_id = 0;
  std::uint32_t operator_id = 0;
  std::uint32_t node_id = 0;  // the operator's node
  bool operator==(const RemoteOperator&) const = default;
};

struct RemoteRoutesConfig {
  /// A remote operator not heard for this long is gone.
  std::int64_t remote_operator_timeout_us = 3'000'000;
  /// How often an operator's node announces each of its operators to the robot's node.
  std::int64_t interest_period_us = 1'000'000;
  /// Remote operators kept at most (others are counted and ignored).
  std::size_t max_remote_operators = 4096;
  void validate() const;
};

struct RemoteRoutesCounters {
  std::array<std::uint64_t, kDownVerdicts> down{};
  std::uint64_t up_delivered = 0, up_from_other_node = 0, up_not_robot_traffic = 0;
  std::uint64_t remote_operators_ignored = 0, remote_operators_gone = 0;
};

class RemoteRoutes {
 public:
  /// Validates the configuration (std::invalid_argument).
  explicit RemoteRoutes(const RemoteRoutesConfig& config);

  /// An envelope on robot_id's `down` subject from node from_node, about operator_id.
  /// attached_here: the robot is attached to this node (its hello accepted, not superseded).
  DownVerdict on_down(std::uint32_t robot_id, std::uint32_t operator_id, std::uint32_t from_node,
                      const protocol::Message& message, bool attached_here, std::int64_t now_us);
  /// Remote operators not heard for the time-out, forgotten now (robots left without any watcher
  /// are reported by take_watch_changes).
  std::vector<RemoteOperator> expire(std::int64_t now_us);
  /// The robot left this node (superseded or expired): its remote operators are forgotten.
  void forget_robot(std::uint32_t robot_id);
  /// Robots whose "someone remote is watching" changed since the last call: (robot, watched).
  std::vector<std::pair<std::uint32_t, bool>> take_watch_changes();
  [[nodiscard]] bool watched(std::uint32_t robot_id) const;

  /// An envelope on robot_id's `up` subject from from_node; recorded_node: where the attach bucket
  /// records the robot (0: nowhere known). True: deliver it to the robot's operators here.
  bool accept_up(std::uint32_t from_node, std::uint32_t recorded_node, const protocol::Message& message);

  /// The operators to announce now, once an interest period each: `bound` lists (robot, operator)
  /// of this node's operators whose robot is not attached here.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> due_interest(
      const std::vector<std::pair<std::uint32_t, std::uint32_t>>& bound, std::int64_t now_us);
  /// Announce the operators of this robot at the next due_interest (the robot has moved).
  void announce_soon(std::uint32_t robot_id);

  [[nodiscard]] const RemoteRoutesCounters& counters() const { return counters_; }
  [[nodiscard]] std::size_t remote_operators() const { return remote_.size(); }

 private:
  struct Heard {
    std::uint32_t node_id = 0;
    std::int64_t last_heard_us = 0;
  };
  /// Records robot_id's watched state after a change of its remote operators.
  void note_watch(std::uint32_t robot_id, bool was_watched);

  RemoteRoutesConfig config_;
  std::map<std::pair<std::uint32_t, std::uint32_t>, Heard> remote_;  // (robot, operator)
  std::map<std::uint32_t, bool> watch_changes_;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::int64_t> next_interest_us_;  // (robot, operator)
  RemoteRoutesCounters counters_;
};

}  // namespace fogbot::server::cluster
