#pragma once
// Encoding and authenticated decoding of fogbot datagrams. Pure: no sockets, no clock.
#include <cstdint>
#include <span>

#include "protocol/keys.hpp"
#include "protocol/messages.hpp"

namespace fogbot::protocol {

/// Why a datagram was rejected. Every reject is counted by the caller; none throws or crashes.
enum class Reject : std::uint8_t {
  none = 0,
  truncated,       // shorter than header + tag
  too_large,       // longer than kMaxDatagramBytes
  bad_magic,
  bad_version,
  unknown_type,
  bad_length,      // payload length field disagrees with the datagram, or the payload's own layout
  unknown_sender,  // no key for the sender id
  bad_tag,         // authentication failed
  bad_value,       // a field out of its range (NaN, unknown enum, count too large)
  replay,          // a sequence number already accepted (duplicate or replay)
  too_old,         // a sequence number behind the anti-replay window
  count_           // number of reasons, for counter arrays
};
inline constexpr std::size_t kRejectReasons = static_cast<std::size_t>(Reject::count_);
const char* to_string(Reject reason);

/// Encodes header + message, authenticated with `key`, into `out` (at least kMaxDatagramBytes).
/// Returns the datagram length, or 0 when the message does not fit a datagram (a programmer error the
/// caller must avoid, e.g. an oversized frame fragment).
std::size_t encode(const Header& header, const Message& message, const Key& key,
                   std::span<std::uint8_t> out);

/// Reads the sender id of a datagram without trusting anything else (to pick the key).
bool peek_sender(std::span<const std::uint8_t> datagram, std::uint32_t& sender_id);
/// The header's message type byte of a datagram, unchecked and unauthenticated (an ingress policer
/// picks a bucket by it); 0 for a datagram shorter than the header.
std::uint8_t peek_type(std::span<const std::uint8_t> datagram);

struct DecodeResult {
  Reject reject = Reject::none;
  Packet packet;
  [[nodiscard]] bool ok() const { return reject == Reject::none; }
};

/// Parses and authenticates one datagram with the key of its sender. No replay check (see Receiver).
/// FrameFragment::data of the result views `datagram`.
DecodeResult decode(std::span<const std::uint8_t> datagram, const Keyring& keys);

}  // namespace fogbot::protocol
