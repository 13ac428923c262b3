#include "server/cluster/fleet_list.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::server::cluster {
namespace {

float to_ms(std::int64_t us) { return static_cast<float>(us) / 1000.0F; }

}  // namespace

void FleetListConfig::validate() const {
  if (silent_after_us <= 0) throw std::invalid_argument("silent_after_us must be > 0");
  if (summary_stale_us <= 0) throw std::invalid_argument("summary_stale_us must be > 0");
  if (max_robots_per_node == 0) throw std::invalid_argument("max_robots_per_node must be > 0");
}

FleetList::FleetList(const FleetListConfig& config) : config_((config.validate(), config)) {}

protocol::RobotListEntry FleetList::local_entry(const Session& robot, std::uint32_t own_node, std::int64_t now_us) const {
  const std::int64_t age_us = std::max<std::int64_t>(0, now_us - robot.last_heard_us);
  return protocol::RobotListEntry{robot.id, own_node,
                                  age_us > config_.silent_after_us ? protocol::RobotLinkState::silent
                                                                   : protocol::RobotLinkState::online,
                                  to_ms(robot.clock.smoothed_rtt_us()), to_ms(age_us)};
}

std::vector<protocol::RobotList> FleetList::summary(const SessionTable& sessions, std::uint32_t summary_id,
                                                    std::int64_t now_us) const {
  std::vector<protocol::RobotListEntry> entries;
  for (const auto& [id, session] : sessions.all()) {
    if (session.role == protocol::PeerRole::robot) entries.push_back(local_entry(session, 0, now_us));
  }
  std::vector<protocol::RobotList> pages;
  const auto total = static_cast<std::uint16_t>(std::min<std::size_t>(entries.size(), 0xFFFF));
  // At least one page, empty when no robot is here: the summary also says the node is alive.
  for (std::size_t first = 0; first == 0 || first < total; first += protocol::kMaxListEntries) {
    protocol::RobotList page;
    page.request_id = summary_id;
    page.first = static_cast<std::uint16_t>(first);
    page.total = total;
    page.count = static_cast<std::uint8_t>(std::min<std::size_t>(protocol::kMaxListEntries, total - first));
    std::copy_n(entries.begin() + static_cast<std::ptrdiff_t>(first), page.count, page.entries.begin());
    pages.push_back(page);
  }
  return pages;
}

void FleetList::on_summary(std::uint32_t node_id, const protocol::RobotList& page, std::int64_t now_us) {
  auto& robots = nodes_[node_id];
  const std::size_t count = std::min<std::size_t>(page.count, protocol::kMaxListEntries);
  for (std::size_t i = 0; i < count; ++i) {
    protocol::RobotListEntry entry = page.entries[i];
    entry.node_id = node_id;  // a node speaks for its own robots only
    if (!robots.contains(entry.robot_id) && robots.size() >= config_.max_robots_per_node) {
      ++entries_ignored_;
      continue;
    }
    robots.insert_or_assign(entry.robot_id, Heard{entry, now_us});
  }
}

void FleetList::expire(std::int64_t now_us) {
  for (auto node = nodes_.begin(); node != nodes_.end();) {
    std::erase_if(node->second, [&](const auto& kv) { return now_us - kv.second.received_us > config_.summary_stale_us; });
    node = node->second.empty() ? nodes_.erase(node) : std::next(node);
  }
}

protocol::RobotList FleetList::page(const protocol::ListRequest& request, const FleetView& view, std::int64_t now_us) const {
  // Every robot the node can name: its keys, the bucket's records, its sessions, fresh summaries.
  std::set<std::uint32_t> robots;
  auto consider = [&](std::uint32_t id) {
    if (id != 0 && (!view.allowed || view.allowed(id))) robots.insert(id);
  };
  if (view.known) for (const std::uint32_t id : *view.known) consider(id);
  if (view.recorded) for (const auto& [id, node] : *view.recorded) consider(id);
  if (view.sessions) {
    for (const auto& [id, s] : view.sessions->all()) {
      if (s.role == protocol::PeerRole::robot) consider(id);
    }
  }
  for (const auto& [node, heard] : nodes_) {
    for (const auto& [id, h] : heard) {
      if (now_us - h.received_us <= config_.summary_stale_us) consider(id);
    }
  }

  protocol::RobotList list;
  list.request_id = request.request_id;
  list.first = request.first;
  list.total = static_cast<std::uint16_t>(std::min<std::size_t>(robots.size(), 0xFFFF));
  auto it = robots.begin();
  std::advance(it, std::min<std::size_t>(request.first, robots.size()));
  for (; it != robots.end() && list.count < protocol::kMaxListEntries; ++it) {
    const std::uint32_t id = *it;
    protocol::RobotListEntry entry{id, 0, protocol::RobotLinkState::offline, 0, 0};
    const Session* here = view.sessions ? view.sessions->find(id) : nullptr;
    std::uint32_t recorded = 0;
    if (view.recorded) {
      if (const auto r = view.recorded->find(id); r != view.recorded->end()) recorded = r->second;
    }
    if (here != nullptr && here->role == protocol::PeerRole::robot) {
      entry = local_entry(*here, view.own_node, now_us);
    } else {
      // The recorded node's summary first; without a record, any fresh summary that lists it.
      const Heard* best = nullptr;
      for (const auto& [node, heard] : nodes_) {
        const auto h = heard.find(id);
        if (h == heard.end() || now_us - h->second.received_us > config_.summary_stale_us) continue;
        if (node == recorded || (recorded == 0 && (best == nullptr || h->second.received_us > best->received_us))) {
          best = &h->second;
        }
      }
      if (best != nullptr) {
        entry = best->entry;
        // The summary's age adds to the robot's: it was heard that long before the summary came.
        const std::int64_t summary_age_us = now_us - best->received_us;
        entry.heard_age_ms += to_ms(summary_age_us);
        if (entry.heard_age_ms > to_ms(config_.silent_after_us)) entry.state = protocol::RobotLinkState::silent;
      } else {
        entry.node_id = recorded;  // its last node, which no longer reports it
      }
    }
    list.entries[list.count++] = entry;
  }
  return list;
}

}  // namespace fogbot::server::cluster
