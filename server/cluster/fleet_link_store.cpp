// FleetLink's key-value side: the attach bucket's watch and write results, and the pickup
// checkpoints (written at the controller's rate, read when a robot attaches).
#include "server/cluster/fleet_link.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::server::cluster {
namespace {

std::size_t bucket_index(Bucket bucket) { return static_cast<std::size_t>(bucket); }

}  // namespace

void FleetLink::on_kv(KvResult result) {
  const std::int64_t now_us = host_.now_us();
  KvFigures& figures = result.kind == KvOpKind::get ? measured_.reads[bucket_index(result.bucket)]
                                                    : measured_.writes[bucket_index(result.bucket)];
  const std::int64_t seen_us = now_us - result.queued_us;
  figures.call_us.add(static_cast<double>(result.call_us));
  figures.seen_us.add(static_cast<double>(seen_us));
  switch (result.status) {
    case KvStatus::ok: ++figures.ok; break;
    case KvStatus::not_found: ++figures.not_found; break;
    case KvStatus::conflict: ++figures.conflict; break;
    case KvStatus::failed: ++figures.failed; break;
  }
  if (result.status == KvStatus::failed) {
    if (figures.failing_since_us < 0) figures.failing_since_us = result.queued_us;
    figures.last_error = result.error;
  } else if (figures.failing_since_us >= 0) {
    figures.longest_failing_us = std::max(figures.longest_failing_us, result.queued_us - figures.failing_since_us);
    figures.failing_since_us = -1;
  }
  if (seen_us > FleetMeasurements::kSlowUs && measured_.slow.size() < FleetMeasurements::kMaxSlow) {
    measured_.slow.push_back(SlowKvOp{static_cast<double>(now_us - measured_.start_us) * 1e-6, to_string(result.bucket),
                                      to_string(result.kind), to_string(result.status), seen_us});
  }
  if (result.bucket == Bucket::attach) {
    on_attach_result(result, now_us);
  } else if (result.kind == KvOpKind::get) {
    on_checkpoint_read(result, now_us);
  }
  pump(now_us);
}

void FleetLink::on_attach_result(const KvResult& result, std::int64_t now_us) {
  const auto it = writes_in_flight_.find(result.tag);
  if (it == writes_in_flight_.end()) return;
  const AttachWrite write = it->second;
  writes_in_flight_.erase(it);
  if (result.status == KvStatus::ok) {
    registry_.on_write_done(write, result.revision, now_us);
  } else if (result.status == KvStatus::conflict) {
    std::optional<AttachRecord> current;
    if (result.current) {
      const RecordResult read = decode_record(result.current->value, keys_);
      // An unreadable value is no node's record: node 0, which the registry overwrites.
      current = read.ok() ? AttachRecord{read.record.node_id, read.record.epoch, result.current->revision}
                          : AttachRecord{0, 0, result.current->revision};
      if (!read.ok()) ++measured_.record_rejects[static_cast<std::size_t>(read.reject)];
    }
    registry_.on_write_conflict(write, current, now_us);
  } else {
    registry_.on_write_failed(write, now_us);
  }
}

void FleetLink::on_watch(const KvEntry& entry) {
  const std::uint32_t robot_id = robot_of_key(entry.key);
  if (robot_id == 0) {
    ++measured_.bad_keys;
    return;
  }
  if (entry.deleted) {
    registry_.on_record(robot_id, std::nullopt);
  } else {
    const RecordResult read = decode_record(entry.value, keys_);
    if (!read.ok()) {
      ++measured_.record_rejects[static_cast<std::size_t>(read.reject)];
      return;
    }
    if (read.record.kind != RecordKind::attach || read.record.robot_id != robot_id) {
      ++measured_.wrong_record;
      return;
    }
    registry_.on_record(robot_id, AttachRecord{read.record.node_id, read.record.epoch, entry.revision});
  }
  pump(host_.now_us());
}

void FleetLink::on_checkpoint_read(const KvResult& result, std::int64_t now_us) {
  const std::uint32_t robot_id = robot_of_key(result.key);
  std::optional<SignedRecord> record;
  if (result.status == KvStatus::ok && result.current) {
    RecordResult read = decode_record(result.current->value, keys_);
    if (read.ok() && read.record.kind == RecordKind::checkpoint && read.record.robot_id == robot_id) {
      record = std::move(read.record);
    } else {
      ++measured_.checkpoints_unreadable;
    }
  }
  checkpoints_.on_read(robot_id, std::move(record), host_.wall_now_us(), now_us);
}

void FleetLink::on_cloud_tick(std::int64_t now_us) {
  for (const auto& [robot_id, epoch] : attached_epoch_) {
    const bool here = robot_here(robot_id);
    switch (checkpoints_.on_step(robot_id, here, host_.relay.pickup_active(robot_id))) {
      case CheckpointAction::none: break;
      case CheckpointAction::write: {
        std::vector<std::uint8_t> bytes;
        try {
          bytes = encode_checkpoint(host_.export_robot(robot_id));
        } catch (const std::invalid_argument&) {
          ++measured_.encode_failed;  // a count beyond a capacity, which no owner produces
          break;
        }
        KvRequest put{Bucket::pickup, KvOpKind::put, robot_key(robot_id),
                      signed_value(RecordKind::checkpoint, robot_id, epoch, now_us, std::move(bytes)), 0, 0, now_us};
        if (!link_->kv(std::move(put))) ++measured_.writes[bucket_index(Bucket::pickup)].refused;
        break;
      }
      case CheckpointAction::erase:
        if (!link_->kv(KvRequest{Bucket::pickup, KvOpKind::erase, robot_key(robot_id), {}, 0, 0, now_us})) {
          ++measured_.writes[bucket_index(Bucket::pickup)].refused;
        }
        break;
    }
  }
}

}  // namespace fogbot::server::cluster
