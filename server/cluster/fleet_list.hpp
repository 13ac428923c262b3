#pragma once
// The fleet's robots as an operator's `fogbot-console --list` shows them (protocol::ListRequest,
// protocol::RobotList): every robot this node has a key for or a record of, the node it is
// attached to (the attach bucket), and its link health as that node last summarised it
// (`<prefix>.health.<N>`, 1 Hz; this node's own robots from its sessions). Also builds this node's
// own summary. Pure: time is an argument. A single server uses it too, with no other node.
#include <cstdint>
#include <functional>
#include <map>
#include <set>
#include <vector>

#include "protocol/messages.hpp"
#include "server/sessions.hpp"

namespace fogbot::server::cluster {

struct FleetListConfig {
  /// A robot not heard for longer than this is `silent` (docs/protocol.md, RobotLinkState).
  std::int64_t silent_after_us = 1'000'000;
  /// A node's summary older than this is ignored: its robots show as offline.
  std::int64_t summary_stale_us = 3'000'000;
  /// Robots kept per node summary.
  std::size_t max_robots_per_node = 4096;
  void validate() const;
};

/// What an operator's list request needs of the node.
struct FleetView {
  std::uint32_t own_node = 0;
  const SessionTable* sessions = nullptr;        // this node's robots (their session here)
  const std::set<std::uint32_t>* known = nullptr;  // robot ids of the key directory
  /// The attach bucket's records: robot -> node (empty on a single server).
  const std::map<std::uint32_t, std::uint32_t>* recorded = nullptr;
  /// Whether the operator may see (drive) a robot: the access list.
  std::function<bool(std::uint32_t robot_id)> allowed;
};

class FleetList {
 public:
  /// Validates the configuration (std::invalid_argument).
  explicit FleetList(const FleetListConfig& config);

  /// This node's summary of its robots (those with a session here), as RobotList pages of at most
  /// kMaxListEntries (request_id: the summary's number); one empty page when it has none.
  [[nodiscard]] std::vector<protocol::RobotList> summary(const SessionTable& sessions, std::uint32_t summary_id,
                                                         std::int64_t now_us) const;
  /// One page of another node's summary, received now.
  void on_summary(std::uint32_t node_id, const protocol::RobotList& page, std::int64_t now_us);
  /// Forgets summaries older than the stale time.
  void expire(std::int64_t now_us);

  /// The page of the fleet's list that `request` asks for.
  [[nodiscard]] protocol::RobotList page(const protocol::ListRequest& request, const FleetView& view,
                                         std::int64_t now_us) const;

  [[nodiscard]] std::uint64_t entries_ignored() const { return entries_ignored_; }

 private:
  struct Heard {
    protocol::RobotListEntry entry;
    std::int64_t received_us = 0;
  };
  /// The entry of a robot with a session here.
  [[nodiscard]] protocol::RobotListEntry local_entry(const Session& robot, std::uint32_t own_node,
                                                     std::int64_t now_us) const;

  FleetListConfig config_;
  std::map<std::uint32_t, std::map<std::uint32_t, Heard>> nodes_;  // node -> robot -> last summary entry
  std::uint64_t entries_ignored_ = 0;
};

}  // namespace fogbot::server::cluster
