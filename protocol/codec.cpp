#include "protocol/codec.hpp"

#include <sodium.h>

#include "protocol/payload.hpp"
#include "protocol/wire.hpp"

namespace fogbot::protocol {
namespace {

static_assert(crypto_auth_BYTES == kTagBytes);
static_assert(crypto_auth_KEYBYTES == kKeyBytes);
static_assert(std::variant_size_v<Message> == static_cast<std::size_t>(MessageType::camera_feedback),
              "Message alternatives are in MessageType order, starting at hello = 1");
// libsodium must be initialised before use; sodium_init() is idempotent and thread-safe.
[[maybe_unused]] const bool sodium_ready = sodium_init() >= 0;


}  // namespace

std::size_t encode(const Header& header, const Message& message, const Key& key,
                   std::span<std::uint8_t> out) {
  if (out.size() < kMaxDatagramBytes) return 0;
  WireWriter w(out.first(kMaxDatagramBytes - kTagBytes));
  w.put(kMagic);
  w.put(kVersion);
  w.put(type_of(message));
  w.put(header.sender_id);
  w.put(header.seq);
  w.put(header.send_time_us);
  const std::size_t length_at = w.size();
  w.put(std::uint16_t{0});
  write_payload(w, message);
  if (!w.ok()) return 0;
  const std::size_t payload = w.size() - kHeaderBytes;
  w.patch_u16(length_at, static_cast<std::uint16_t>(payload));
  crypto_auth(out.data() + w.size(), out.data(), w.size(), key.bytes.data());
  return w.size() + kTagBytes;
}

bool peek_sender(std::span<const std::uint8_t> datagram, std::uint32_t& sender_id) {
  if (datagram.size() < kHeaderBytes) return false;
  WireReader r(datagram.subspan(4, 4));
  sender_id = r.get<std::uint32_t>();
  return true;
}

std::uint8_t peek_type(std::span<const std::uint8_t> datagram) {
  return datagram.size() < kHeaderBytes ? 0 : datagram[3];  // after the magic u16 and the version u8
}

DecodeResult decode(std::span<const std::uint8_t> datagram, const Keyring& keys) {
  DecodeResult result;
  if (datagram.size() > kMaxDatagramBytes) {
    result.reject = Reject::too_large;
    return result;
  }
  if (datagram.size() < kHeaderBytes + kTagBytes) {
    result.reject = Reject::truncated;
    return result;
  }
  WireReader r(datagram);
  const auto magic = r.get<std::uint16_t>();
  const auto version = r.get<std::uint8_t>();
  const auto type = r.get<std::uint8_t>();
  Header& h = result.packet.header;
  h.sender_id = r.get<std::uint32_t>();
  h.seq = r.get<std::uint64_t>();
  h.send_time_us = r.get<std::int64_t>();
  const auto payload_len = r.get<std::uint16_t>();
  if (magic != kMagic) {
    result.reject = Reject::bad_magic;
  } else if (version != kVersion) {
    result.reject = Reject::bad_version;
  } else if (!known_message_type(type)) {
    result.reject = Reject::unknown_type;
  } else if (kHeaderBytes + payload_len + kTagBytes != datagram.size()) {
    result.reject = Reject::bad_length;
  }
  if (!result.ok()) return result;
  h.type = static_cast<MessageType>(type);

  const Key* key = keys.find(h.sender_id);
  if (key == nullptr) {
    result.reject = Reject::unknown_sender;
    return result;
  }
  const std::size_t signed_len = kHeaderBytes + payload_len;
  if (crypto_auth_verify(datagram.data() + signed_len, datagram.data(), signed_len, key->bytes.data()) != 0) {
    result.reject = Reject::bad_tag;
    return result;
  }
  WireReader payload(datagram.subspan(kHeaderBytes, payload_len));
  result.reject = read_payload(h.type, payload, result.packet.message);
  return result;
}

}  // namespace fogbot::protocol
