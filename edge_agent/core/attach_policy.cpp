#include "edge_agent/core/attach_policy.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace fogbot::edge {
namespace {

const AttachConfig& validated(const AttachConfig& config) {
  config.validate();
  return config;
}

RelayRotationConfig rotation_config(const AttachConfig& config) {
  RelayRotationConfig rotation;
  rotation.nodes = config.node_ids.size();
  rotation.silence_us = config.silence_us;
  rotation.refusal_wait_us = config.refusal_wait_us;
  return rotation;
}

}  // namespace

void AttachConfig::validate() const {
  if (node_ids.empty()) throw std::invalid_argument("attach: node_ids is empty");
  for (std::size_t i = 0; i < node_ids.size(); ++i) {
    if (node_ids[i] == 0) throw std::invalid_argument("attach: node_ids holds 0, which is no node");
    if (std::count(node_ids.begin(), node_ids.end(), node_ids[i]) > 1) {
      throw std::invalid_argument("attach: node id " + std::to_string(node_ids[i]) + " is repeated");
    }
  }
  if (silence_us <= 0) throw std::invalid_argument("attach: silence_us must be positive");
  if (refusal_wait_us <= 0) throw std::invalid_argument("attach: refusal_wait_us must be positive");
  if (first_epoch == 0) throw std::invalid_argument("attach: first_epoch must be positive");
}

const char* to_string(Admission admission) {
  switch (admission) {
    case Admission::obey: return "obey";
    case Admission::other_node: return "other_node";
    case Admission::wrong_address: return "wrong_address";
    case Admission::unknown_node: return "unknown_node";
  }
  return "unknown";
}

AttachPolicy::AttachPolicy(const AttachConfig& config, int64_t now_us)
    : config_(validated(config)),
      rotation_(rotation_config(config_), now_us),
      epoch_(config_.first_epoch),
      counts_(config_.node_ids.size()) {
  attachments_.reserve(kMaxAttachments);
  begin_attachment(now_us);
}

std::optional<std::size_t> AttachPolicy::index_of(uint32_t sender_id) const {
  for (std::size_t i = 0; i < config_.node_ids.size(); ++i) {
    if (config_.node_ids[i] == sender_id) return i;
  }
  return std::nullopt;
}

void AttachPolicy::begin_attachment(int64_t now_us) {
  if (attachments_.size() == kMaxAttachments) attachments_.erase(attachments_.begin());
  attachments_.push_back(Attachment{attached_id(), epoch_, now_us, std::nullopt, std::nullopt});
  ++attachments_total_;
}

Admission AttachPolicy::admit(uint32_t sender_id, std::optional<std::size_t> from_node, int64_t now_us) {
  const std::optional<std::size_t> sender = index_of(sender_id);
  if (!sender) return Admission::unknown_node;
  NodeCounts& counts = counts_[*sender];
  if (*sender != attached()) {
    ++counts.other_node;
    return Admission::other_node;
  }
  // The attached node's key, from somewhere else: a reflection, or a spoofer that has the key.
  if (from_node != sender) {
    ++counts.wrong_address;
    return Admission::wrong_address;
  }
  ++counts.admitted;
  rotation_.on_heard(now_us);
  return Admission::obey;
}

void AttachPolicy::on_hello_result(bool accepted, int64_t now_us) {
  rotation_.on_hello_result(accepted, now_us);
  if (accepted && !attachments_.back().accepted_us) attachments_.back().accepted_us = now_us;
}

void AttachPolicy::on_command_obeyed(bool drive, int64_t now_us) {
  NodeCounts& counts = counts_[attached()];
  ++counts.commands;
  counts.last_command_us = now_us;
  if (drive && !attachments_.back().first_drive_us) attachments_.back().first_drive_us = now_us;
}

std::optional<AttachMove> AttachPolicy::tick(int64_t now_us) {
  const std::optional<std::size_t> moved = rotation_.tick(now_us);
  if (!moved) return std::nullopt;
  ++epoch_;
  begin_attachment(now_us);
  return AttachMove{*moved, attached_id(), epoch_};
}

}  // namespace fogbot::edge
