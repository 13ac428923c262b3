#include "protocol/cluster_envelope.hpp"

#include <sodium.h>

#include "protocol/payload.hpp"
#include "protocol/wire.hpp"

namespace fogbot::protocol {
std::size_t encode_envelope(const Header& header, std::uint32_t robot_id, std::uint32_t peer_id,
                            const Message& message, const Key& key, std::span<std::uint8_t> out) {
  if (out.size() < kMaxEnvelopeBytes) return 0;
  WireWriter w(out.first(kMaxEnvelopeBytes - kTagBytes));
  w.put(kEnvelopeMagic);
  w.put(kVersion);
  w.put(type_of(message));
  w.put(header.sender_id);
  w.put(header.seq);
  w.put(header.send_time_us);
  w.put(robot_id);
  w.put(peer_id);
  const std::size_t length_at = w.size();
  w.put(std::uint16_t{0});
  write_payload(w, message);
  if (!w.ok()) return 0;
  w.patch_u16(length_at, static_cast<std::uint16_t>(w.size() - kEnvelopeHeaderBytes));
  crypto_auth(out.data() + w.size(), out.data(), w.size(), key.bytes.data());
  return w.size() + kTagBytes;
}

EnvelopeResult decode_envelope(std::span<const std::uint8_t> bytes, const Keyring& keys) {
  EnvelopeResult result;
  if (bytes.size() > kMaxEnvelopeBytes) {
    result.reject = Reject::too_large;
    return result;
  }
  if (bytes.size() < kEnvelopeHeaderBytes + kTagBytes) {
    result.reject = Reject::truncated;
    return result;
  }
  WireReader r(bytes);
  const auto magic = r.get<std::uint16_t>();
  const auto version = r.get<std::uint8_t>();
  const auto type = r.get<std::uint8_t>();
  Envelope& e = result.envelope;
  e.header.sender_id = r.get<std::uint32_t>();
  e.header.seq = r.get<std::uint64_t>();
  e.header.send_time_us = r.get<std::int64_t>();
  e.robot_id = r.get<std::uint32_t>();
  e.peer_id = r.get<std::uint32_t>();
  const auto payload_len = r.get<std::uint16_t>();
  if (magic != kEnvelopeMagic) {
    result.reject = Reject::bad_magic;
  } else if (version != kVersion) {
    result.reject = Reject::bad_version;
  } else if (!known_message_type(type)) {
    result.reject = Reject::unknown_type;
  } else if (kEnvelopeHeaderBytes + payload_len + kTagBytes != bytes.size()) {
    result.reject = Reject::bad_length;
  }
  if (!result.ok()) return result;
  e.header.type = static_cast<MessageType>(type);
  const Key* key = keys.find(e.header.sender_id);
  if (key == nullptr || keys.role_of(e.header.sender_id) != PeerRole::server) {
    result.reject = Reject::unknown_sender;
    return result;
  }
  const std::size_t signed_len = kEnvelopeHeaderBytes + payload_len;
  if (crypto_auth_verify(bytes.data() + signed_len, bytes.data(), signed_len, key->bytes.data()) != 0) {
    result.reject = Reject::bad_tag;
    return result;
  }
  WireReader payload(bytes.subspan(kEnvelopeHeaderBytes, payload_len));
  result.reject = read_payload(e.header.type, payload, e.message);
  return result;
}

EnvelopeResult EnvelopeReceiver::accept(std::span<const std::uint8_t> bytes) {
  EnvelopeResult result = decode_envelope(bytes, *keys_);
  // The window moves only after the tag verified (RFC 4303 3.4.3), as for datagrams.
  if (result.ok()) result.reject = windows_[result.envelope.header.sender_id].accept(result.envelope.header.seq);
  if (result.ok()) {
    ++accepted_;
  } else {
    ++rejects_[static_cast<std::size_t>(result.reject)];
  }
  return result;
}

}  // namespace fogbot::protocol
