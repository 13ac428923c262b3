#include "server/cluster/remote_routes.hpp"

#include <algorithm>
#include <stdexcept>
#include <type_traits>
#include <variant>

namespace fogbot::server::cluster {
namespace {

template <typename... Ms>
bool holds_one_of(const protocol::Message& message) {
  return (std::holds_alternative<Ms>(message) || ...);
}

/// What operators send that a robot's node relays (Relay::on_remote_command judges each).
bool is_operator_command(const protocol::Message& m) {
  return holds_one_of<protocol::Drive, protocol::Stop, protocol::EStop, protocol::EStopRelease, protocol::Arm,
                      protocol::Mode>(m);
}

/// What a robot's node sends its operators.
bool is_robot_traffic(const protocol::Message& m) {
  return holds_one_of<protocol::Telemetry, protocol::Event, protocol::Detections, protocol::PickupStatus,
                      protocol::FrameFragment>(m);
}

}  // namespace

const char* to_string(DownVerdict verdict) {
  switch (verdict) {
    case DownVerdict::command: return "command";
    case DownVerdict::interest: return "interest";
    case DownVerdict::not_attached: return "not_attached";
    case DownVerdict::not_a_command: return "not_a_command";
  }
  return "?";
}

SubscriptionChange diff_subscriptions(const std::set<Subscription>& held, const std::set<Subscription>& wanted) {
  SubscriptionChange change;
  std::set_difference(wanted.begin(), wanted.end(), held.begin(), held.end(), std::back_inserter(change.subscribe));
  std::set_difference(held.begin(), held.end(), wanted.begin(), wanted.end(), std::back_inserter(change.unsubscribe));
  return change;
}

void RemoteRoutesConfig::validate() const {
  if (remote_operator_timeout_us < 100'000) throw std::invalid_argument("remote_operator_timeout_us must be at least 100 ms");
  if (interest_period_us <= 0 || interest_period_us >= remote_operator_timeout_us) {
    throw std::invalid_argument("interest_period_us must be > 0 and below remote_operator_timeout_us");
  }
  if (max_remote_operators == 0) throw std::invalid_argument("max_remote_operators must be > 0");
}

RemoteRoutes::RemoteRoutes(const RemoteRoutesConfig& config) : config_((config.validate(), config)) {}

DownVerdict RemoteRoutes::on_down(std::uint32_t robot_id, std::uint32_t operator_id, std::uint32_t from_node,
                                  const protocol::Message& message, bool attached_here, std::int64_t now_us) {
  const bool hello = std::holds_alternative<protocol::Hello>(message);
  DownVerdict verdict = DownVerdict::not_a_command;
  if (!hello && !is_operator_command(message)) {
    verdict = DownVerdict::not_a_command;
  } else if (!attached_here) {
    verdict = DownVerdict::not_attached;
  } else {
    verdict = hello ? DownVerdict::interest : DownVerdict::command;
    const bool was = watched(robot_id);
    const auto key = std::make_pair(robot_id, operator_id);
    if (operator_id == 0) {
      // Not an operator: nobody to send the robot's traffic to.
    } else if (const auto it = remote_.find(key); it != remote_.end()) {
      it->second = Heard{from_node, now_us};
    } else if (remote_.size() < config_.max_remote_operators) {
      remote_.emplace(key, Heard{from_node, now_us});
    } else {
      ++counters_.remote_operators_ignored;
    }
    note_watch(robot_id, was);
  }
  ++counters_.down[static_cast<std::size_t>(verdict)];
  return verdict;
}

std::vector<RemoteOperator> RemoteRoutes::expire(std::int64_t now_us) {
  std::vector<RemoteOperator> gone;
  for (auto it = remote_.begin(); it != remote_.end();) {
    if (now_us - it->second.last_heard_us > config_.remote_operator_timeout_us) {
      gone.push_back(RemoteOperator{it->first.first, it->first.second, it->second.node_id});
      it = remote_.erase(it);
    } else {
      ++it;
    }
  }
  for (const RemoteOperator& op : gone) note_watch(op.robot_id, true);
  counters_.remote_operators_gone += gone.size();
  return gone;
}

void RemoteRoutes::forget_robot(std::uint32_t robot_id) {
  const bool was = watched(robot_id);
  const auto first = remote_.lower_bound(std::make_pair(robot_id, std::uint32_t{0}));
  auto last = first;
  while (last != remote_.end() && last->first.first == robot_id) ++last;
  remote_.erase(first, last);
  note_watch(robot_id, was);
}

std::vector<std::pair<std::uint32_t, bool>> RemoteRoutes::take_watch_changes() {
  std::vector<std::pair<std::uint32_t, bool>> changes(watch_changes_.begin(), watch_changes_.end());
  watch_changes_.clear();
  return changes;
}

bool RemoteRoutes::watched(std::uint32_t robot_id) const {
  const auto it = remote_.lower_bound(std::make_pair(robot_id, std::uint32_t{0}));
  return it != remote_.end() && it->first.first == robot_id;
}

void RemoteRoutes::note_watch(std::uint32_t robot_id, bool was_watched) {
  const bool is = watched(robot_id);
  if (is == was_watched) return;
  // A change and its reversal between two calls cancel out.
  if (const auto it = watch_changes_.find(robot_id); it != watch_changes_.end() && it->second != is) {
    watch_changes_.erase(it);
  } else {
    watch_changes_[robot_id] = is;
  }
}

bool RemoteRoutes::accept_up(std::uint32_t from_node, std::uint32_t recorded_node, const protocol::Message& message) {
  if (!is_robot_traffic(message)) {
    ++counters_.up_not_robot_traffic;
    return false;
  }
  if (recorded_node == 0 || from_node != recorded_node) {
    ++counters_.up_from_other_node;
    return false;
  }
  ++counters_.up_delivered;
  return true;
}

std::vector<std::pair<std::uint32_t, std::uint32_t>> RemoteRoutes::due_interest(
    const std::vector<std::pair<std::uint32_t, std::uint32_t>>& bound, std::int64_t now_us) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> due;
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::int64_t> next;  // only the pairs still bound
  for (const auto& pair : bound) {
    const auto it = next_interest_us_.find(pair);
    std::int64_t at = it == next_interest_us_.end() ? now_us : it->second;
    if (now_us >= at) {
      due.push_back(pair);
      at = now_us + config_.interest_period_us;
    }
    next[pair] = at;
  }
  next_interest_us_.swap(next);
  return due;
}

void RemoteRoutes::announce_soon(std::uint32_t robot_id) {
  for (auto& [pair, at] : next_interest_us_) {
    if (pair.first == robot_id) at = 0;
  }
}

}  // namespace fogbot::server::cluster
