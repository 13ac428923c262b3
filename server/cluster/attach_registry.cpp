#include "server/cluster/attach_registry.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::server::cluster {

void AttachRegistryConfig::validate() const {
  if (max_conflicts < 1 || max_conflicts > 100) throw std::invalid_argument("max_conflicts must be 1..100");
  if (retry_after_us < 1'000) throw std::invalid_argument("retry_after_us must be at least 1 ms");
  if (max_robots == 0 || max_robots > 1'000'000) throw std::invalid_argument("max_robots must be 1..1000000");
}

AttachRegistry::AttachRegistry(std::uint32_t own_node, const AttachRegistryConfig& config)
    : own_(own_node), config_((config.validate(), config)) {
  if (own_node == 0) throw std::invalid_argument("own_node must be > 0");
}

bool AttachRegistry::admits(std::uint32_t robot_id, std::uint64_t epoch) {
  bool newer_known = false;
  if (const auto it = records_.find(robot_id); it != records_.end()) {
    const AttachRecord& rec = it->second;
    newer_known = rec.node_id != 0 && (rec.epoch > epoch || (rec.epoch == epoch && rec.node_id != own_));
  }
  if (const auto it = last_epoch_here_.find(robot_id); it != last_epoch_here_.end() && it->second > epoch) {
    newer_known = true;
  }
  if (newer_known) ++counters_.refused_hellos;
  return !newer_known;
}

void AttachRegistry::on_attached(std::uint32_t robot_id, std::uint64_t epoch, std::int64_t now_us) {
  auto& last = last_epoch_here_[robot_id];
  last = std::max(last, epoch);
  const auto it = local_.find(robot_id);
  if (it != local_.end() && it->second.epoch == epoch) return;  // the same attachment, hello repeated
  local_.insert_or_assign(robot_id, Local{epoch, WriteState::due, 0, now_us});
}

void AttachRegistry::on_detached(std::uint32_t robot_id) { local_.erase(robot_id); }

std::vector<AttachWrite> AttachRegistry::due_writes(std::int64_t now_us) {
  std::vector<AttachWrite> writes;
  std::vector<std::uint32_t> lost;
  for (auto& [robot_id, local] : local_) {
    if (local.state != WriteState::due || now_us < local.retry_at_us) continue;
    const auto rec = records_.find(robot_id);
    if (rec == records_.end()) {
      writes.push_back(AttachWrite{robot_id, local.epoch, true, 0});
    } else if (rec->second.node_id == own_ && rec->second.epoch == local.epoch) {
      local.state = WriteState::recorded;  // the watch already shows this attachment
      continue;
    } else if (supersedes(rec->second, local)) {
      lost.push_back(robot_id);
      continue;
    } else {
      writes.push_back(AttachWrite{robot_id, local.epoch, false, rec->second.revision});
    }
    local.state = WriteState::in_flight;
    ++counters_.writes_started;
  }
  for (const std::uint32_t robot_id : lost) supersede(robot_id);
  return writes;
}

void AttachRegistry::on_write_done(const AttachWrite& write, std::uint64_t revision, std::int64_t /*now_us*/) {
  ++counters_.won;
  learn(write.robot_id, AttachRecord{own_, write.epoch, revision});
  if (Local* local = current(write)) {
    local->state = WriteState::recorded;
    local->conflicts = 0;
  }
}

void AttachRegistry::on_write_conflict(const AttachWrite& write, std::optional<AttachRecord> found, std::int64_t now_us) {
  ++counters_.conflicts;
  if (found) {
    learn(write.robot_id, *found);
  } else {
    records_.erase(write.robot_id);  // absent now: the next write creates it
  }
  Local* local = current(write);
  if (local == nullptr) return;
  if (found && supersedes(*found, *local)) {
    supersede(write.robot_id);
    return;
  }
  local->state = WriteState::due;
  if (++local->conflicts >= config_.max_conflicts) {
    local->conflicts = 0;
    local->retry_at_us = now_us + config_.retry_after_us;
  }
}

void AttachRegistry::on_write_failed(const AttachWrite& write, std::int64_t now_us) {
  ++counters_.failures;
  if (Local* local = current(write)) {
    local->state = WriteState::due;
    local->retry_at_us = now_us + config_.retry_after_us;
  }
}

void AttachRegistry::on_record(std::uint32_t robot_id, std::optional<AttachRecord> record) {
  if (!record) {
    records_.erase(robot_id);
    if (const auto it = local_.find(robot_id); it != local_.end() && it->second.state == WriteState::recorded) {
      it->second.state = WriteState::due;  // this node's record was deleted: write it again
    }
    return;
  }
  if (!records_.contains(robot_id) && records_.size() >= config_.max_robots) {
    ++counters_.records_ignored;
    return;
  }
  learn(robot_id, *record);
  const auto it = local_.find(robot_id);
  if (it == local_.end()) return;
  const AttachRecord& now_recorded = records_.at(robot_id);
  if (supersedes(now_recorded, it->second)) {
    supersede(robot_id);
  } else if (now_recorded.node_id == own_ && now_recorded.epoch == it->second.epoch) {
    if (it->second.state == WriteState::due) it->second.state = WriteState::recorded;
  } else if (it->second.state == WriteState::recorded) {
    it->second.state = WriteState::due;  // an older attachment overwrote ours: record ours again
  }
}

std::vector<std::uint32_t> AttachRegistry::take_superseded() {
  std::vector<std::uint32_t> out;
  out.swap(superseded_);
  return out;
}

std::vector<NodeMove> AttachRegistry::take_moves() {
  std::vector<NodeMove> out;
  out.swap(moves_);
  return out;
}

std::optional<AttachRecord> AttachRegistry::record(std::uint32_t robot_id) const {
  const auto it = records_.find(robot_id);
  if (it == records_.end()) return std::nullopt;
  return it->second;
}

std::uint32_t AttachRegistry::node_of(std::uint32_t robot_id) const {
  const auto it = records_.find(robot_id);
  return it == records_.end() ? 0 : it->second.node_id;
}

void AttachRegistry::learn(std::uint32_t robot_id, const AttachRecord& record) {
  const auto it = records_.find(robot_id);
  if (it != records_.end() && record.revision <= it->second.revision) return;
  const std::uint32_t from = it == records_.end() ? 0 : it->second.node_id;
  records_.insert_or_assign(robot_id, record);
  // Bounded like the records: the adapter takes them at every event.
  if (from != record.node_id && moves_.size() < config_.max_robots) moves_.push_back(NodeMove{robot_id, from, record.node_id});
}

bool AttachRegistry::supersedes(const AttachRecord& record, const Local& local) const {
  // The same epoch at another node is a newer attachment too: that node's record took first. A
  // value no node signed (node 0: unreadable) is overwritten, never obeyed.
  return record.node_id != own_ && record.node_id != 0 && record.epoch >= local.epoch;
}

void AttachRegistry::supersede(std::uint32_t robot_id) {
  if (local_.erase(robot_id) == 0) return;
  ++counters_.lost;
  superseded_.push_back(robot_id);
}

AttachRegistry::Local* AttachRegistry::current(const AttachWrite& write) {
  const auto it = local_.find(write.robot_id);
  return it == local_.end() || it->second.epoch != write.epoch ? nullptr : &it->second;
}

}  // namespace fogbot::server::cluster
