#pragma once
// The values a relay node stores in the fleet's key-value buckets (docs/fleet.md, "Buckets"): a
// robot's attachment record and its pickup checkpoint. Both are signed with the writing node's own
// key (a key file of role `server`), as every envelope is, so that a NATS client without a node key
// can neither move a robot's record nor hand a node a pickup to resume. Pure: no sockets, no clock.
//
// Layout (little-endian): magic u16 0x5246 ("FR"), version u8 1, kind u8, node_id u32, robot_id u32,
// epoch u64, wall_us i64, mono_us i64, payload_len u32, payload, tag (HMAC-SHA-512/256, 32 bytes)
// over everything before it.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "protocol/keys.hpp"

namespace fogbot::server::cluster {

inline constexpr std::uint16_t kRecordMagic = 0x5246;
inline constexpr std::size_t kRecordHeaderBytes = 2 + 1 + 1 + 4 + 4 + 8 + 8 + 8 + 4;
/// A checkpoint is a few kilobytes; the bound keeps a forged length from costing memory.
inline constexpr std::size_t kMaxRecordPayloadBytes = 256 * 1024;

enum class RecordKind : std::uint8_t {
  attach = 1,      // robot_id is attached to node_id with this epoch
  checkpoint = 2,  // robot_id's pickup, as node_id last checkpointed it (payload: the codec's bytes)
};

/// One stored value.
struct SignedRecord {
  RecordKind kind = RecordKind::attach;
  std::uint32_t node_id = 0;   // the writing node
  std::uint32_t robot_id = 0;
  std::uint64_t epoch = 0;     // the attachment the record belongs to (Hello::epoch)
  std::int64_t wall_us = 0;    // the writer's wall clock when it wrote: judges a checkpoint's age
  std::int64_t mono_us = 0;    // the writer's monotonic clock at the same moment
  std::vector<std::uint8_t> payload;
  bool operator==(const SignedRecord&) const = default;
};

/// Why a stored value was refused.
enum class RecordReject : std::uint8_t { none, truncated, bad_magic, bad_version, bad_kind, bad_length, unknown_node, bad_tag };
const char* to_string(RecordReject reject);
inline constexpr std::size_t kRecordRejects = 8;

/// The signed bytes of a record. Throws std::invalid_argument when the payload exceeds the bound
/// (a programming error: the codec's checkpoints are far smaller).
std::vector<std::uint8_t> encode_record(const SignedRecord& record, const protocol::Key& key);

struct RecordResult {
  RecordReject reject = RecordReject::none;
  SignedRecord record;
  [[nodiscard]] bool ok() const { return reject == RecordReject::none; }
};

/// Parses and authenticates a stored value: its node_id must have a key of role `server` in `keys`.
RecordResult decode_record(std::span<const std::uint8_t> bytes, const protocol::Keyring& keys);

}  // namespace fogbot::server::cluster
