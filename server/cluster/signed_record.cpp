#include "server/cluster/signed_record.hpp"

#include <sodium.h>

#include <stdexcept>

#include "protocol/wire.hpp"

namespace fogbot::server::cluster {
namespace {

constexpr std::uint8_t kRecordVersion = 1;

}  // namespace

const char* to_string(RecordReject reject) {
  switch (reject) {
    case RecordReject::none: return "none";
    case RecordReject::truncated: return "truncated";
    case RecordReject::bad_magic: return "bad_magic";
    case RecordReject::bad_version: return "bad_version";
    case RecordReject::bad_kind: return "bad_kind";
    case RecordReject::bad_length: return "bad_length";
    case RecordReject::unknown_node: return "unknown_node";
    case RecordReject::bad_tag: return "bad_tag";
  }
  return "?";
}

std::vector<std::uint8_t> encode_record(const SignedRecord& record, const protocol::Key& key) {
  if (record.payload.size() > kMaxRecordPayloadBytes) throw std::invalid_argument("record payload over 256 KiB");
  std::vector<std::uint8_t> out(kRecordHeaderBytes + record.payload.size() + protocol::kTagBytes);
  protocol::WireWriter w(std::span<std::uint8_t>(out).first(out.size() - protocol::kTagBytes));
  w.put(kRecordMagic);
  w.put(kRecordVersion);
  w.put(record.kind);
  w.put(record.node_id);
  w.put(record.robot_id);
  w.put(record.epoch);
  w.put(record.wall_us);
  w.put(record.mono_us);
  w.put(static_cast<std::uint32_t>(record.payload.size()));
  w.put_bytes(record.payload);
  crypto_auth(out.data() + w.size(), out.data(), w.size(), key.bytes.data());
  return out;
}

RecordResult decode_record(std::span<const std::uint8_t> bytes, const protocol::Keyring& keys) {
  RecordResult result;
  if (bytes.size() < kRecordHeaderBytes + protocol::kTagBytes) {
    result.reject = RecordReject::truncated;
    return result;
  }
  protocol::WireReader r(bytes);
  const auto magic = r.get<std::uint16_t>();
  const auto version = r.get<std::uint8_t>();
  const auto kind = r.get<std::uint8_t>();
  SignedRecord& rec = result.record;
  rec.node_id = r.get<std::uint32_t>();
  rec.robot_id = r.get<std::uint32_t>();
  rec.epoch = r.get<std::uint64_t>();
  rec.wall_us = r.get<std::int64_t>();
  rec.mono_us = r.get<std::int64_t>();
  const auto payload_len = r.get<std::uint32_t>();
  if (magic != kRecordMagic) {
    result.reject = RecordReject::bad_magic;
  } else if (version != kRecordVersion) {
    result.reject = RecordReject::bad_version;
  } else if (kind != static_cast<std::uint8_t>(RecordKind::attach) &&
             kind != static_cast<std::uint8_t>(RecordKind::checkpoint)) {
    result.reject = RecordReject::bad_kind;
  } else if (payload_len > kMaxRecordPayloadBytes ||
             kRecordHeaderBytes + payload_len + protocol::kTagBytes != bytes.size()) {
    result.reject = RecordReject::bad_length;
  } else if (keys.find(rec.node_id) == nullptr || keys.role_of(rec.node_id) != protocol::PeerRole::server) {
    result.reject = RecordReject::unknown_node;
  } else {
    const std::size_t signed_len = kRecordHeaderBytes + payload_len;
    if (crypto_auth_verify(bytes.data() + signed_len, bytes.data(), signed_len, keys.find(rec.node_id)->bytes.data()) != 0) {
      result.reject = RecordReject::bad_tag;
    }
  }
  if (!result.ok()) return result;
  rec.kind = kind == static_cast<std::uint8_t>(RecordKind::attach) ? RecordKind::attach : RecordKind::checkpoint;
  rec.payload.assign(bytes.begin() + static_cast<std::ptrdiff_t>(kRecordHeaderBytes),
                     bytes.begin() + static_cast<std::ptrdiff_t>(kRecordHeaderBytes + payload_len));
  return result;
}

}  // namespace fogbot::server::cluster
