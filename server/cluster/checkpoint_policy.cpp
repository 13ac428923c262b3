#include "server/cluster/checkpoint_policy.hpp"

#include <stdexcept>

namespace fogbot::server::cluster {

const char* to_string(ResumeRefusal refusal) {
  switch (refusal) {
    case ResumeRefusal::none: return "none";
    case ResumeRefusal::absent: return "absent";
    case ResumeRefusal::stale: return "stale";
    case ResumeRefusal::own_attachment: return "own_attachment";
    case ResumeRefusal::robot_not_in_pickup: return "robot_not_in_pickup";
    case ResumeRefusal::already_running: return "already_running";
    case ResumeRefusal::waited_too_long: return "waited_too_long";
  }
  return "?";
}

void CheckpointPolicyConfig::validate() const {
  if (fresh_us <= 0) throw std::invalid_argument("checkpoint fresh_us must be > 0");
  if (wait_for_telemetry_us <= 0) throw std::invalid_argument("checkpoint wait_for_telemetry_us must be > 0");
}

CheckpointPolicy::CheckpointPolicy(const CheckpointPolicyConfig& config) : config_((config.validate(), config)) {}

CheckpointAction CheckpointPolicy::on_step(std::uint32_t robot_id, bool robot_here, bool pickup_active) {
  const auto it = writing_.find(robot_id);
  const bool was_running = it != writing_.end();
  if (!robot_here) {
    if (was_running) writing_.erase(it);
    return CheckpointAction::none;
  }
  if (pickup_active) {
    if (!was_running) writing_.emplace(robot_id, true);
    ++counters_.written;
    return CheckpointAction::write;
  }
  if (was_running) {
    writing_.erase(it);
    ++counters_.erased;
    return CheckpointAction::erase;
  }
  return CheckpointAction::none;
}

void CheckpointPolicy::on_left(std::uint32_t robot_id) {
  writing_.erase(robot_id);
  held_.erase(robot_id);
}

bool CheckpointPolicy::on_attached(std::uint32_t robot_id, std::uint64_t epoch, std::int64_t now_us) {
  if (const auto it = held_.find(robot_id); it != held_.end() && it->second.epoch == epoch) return false;
  held_.insert_or_assign(robot_id, Held{epoch, std::nullopt, now_us, false});
  return true;
}

void CheckpointPolicy::on_read(std::uint32_t robot_id, std::optional<SignedRecord> record, std::int64_t wall_now_us,
                               std::int64_t now_us) {
  const auto it = held_.find(robot_id);
  if (it == held_.end() || it->second.read_done) return;  // the robot left, or a late second answer
  ++counters_.read;
  ResumeRefusal refusal = ResumeRefusal::none;
  if (!record) {
    refusal = ResumeRefusal::absent;
  } else if (wall_now_us - record->wall_us > config_.fresh_us) {
    refusal = ResumeRefusal::stale;
  } else if (record->epoch == it->second.epoch) {
    refusal = ResumeRefusal::own_attachment;  // written by this attachment: nothing to resume
  }
  if (refusal != ResumeRefusal::none) {
    refuse(refusal);
    held_.erase(it);
    return;
  }
  it->second.record = std::move(record);
  it->second.read_done = true;
  it->second.read_at_us = now_us;
}

std::optional<SignedRecord> CheckpointPolicy::on_telemetry(std::uint32_t robot_id, bool robot_pickup_active,
                                                           bool local_pickup_active, std::int64_t /*now_us*/) {
  const auto it = held_.find(robot_id);
  if (it == held_.end() || !it->second.read_done) return std::nullopt;
  std::optional<SignedRecord> resume;
  if (local_pickup_active) {
    refuse(ResumeRefusal::already_running);  // an operator started one here: it wins
  } else if (!robot_pickup_active) {
    refuse(ResumeRefusal::robot_not_in_pickup);  // the edge ended it meanwhile (the operator drove, or it timed out)
  } else {
    ++counters_.resumed;
    resume = std::move(it->second.record);
  }
  held_.erase(it);
  return resume;
}

void CheckpointPolicy::expire(std::int64_t now_us) {
  std::erase_if(held_, [&](const auto& kv) {
    const Held& h = kv.second;
    // A read still under way may take as long as the checkpoint stays fresh; a read one waits for
    // the robot's first telemetry.
    const bool too_long = h.read_done ? now_us - h.read_at_us > config_.wait_for_telemetry_us
                                      : now_us - h.read_at_us > config_.fresh_us;
    if (too_long && h.read_done) refuse(ResumeRefusal::waited_too_long);
    return too_long;
  });
}

std::int64_t checkpoint_shift_us(std::optional<std::int64_t> writer_offset_us, const SignedRecord& record,
                                 std::int64_t mono_now_us, std::int64_t wall_now_us) {
  // A writer time t is t - offset here (offset: writer clock minus ours).
  if (writer_offset_us) return -*writer_offset_us;
  // Without an offset: both monotonic clocks against the wall clock, (W_w - M_w) - (W_here - M_here).
  return (record.wall_us - record.mono_us) - (wall_now_us - mono_now_us);
}

}  // namespace fogbot::server::cluster
