#pragma once
// Node-to-node traffic of a relay cluster (docs/fleet.md): one fogbot message about one robot, sent by
// one relay node and authenticated with that node's own key (a key file of role `server`). The layout
// is the datagram's (docs/protocol.md) with two more header fields, the robot and the peer the message
// concerns, under its own magic ("FC"), so that an envelope is never taken for a datagram or the
// reverse. Pure: no sockets, no clock.
#include <array>
#include <cstdint>
#include <map>
#include <span>

#include "protocol/codec.hpp"
#include "protocol/keys.hpp"
#include "protocol/replay_window.hpp"

namespace fogbot::protocol {

inline constexpr std::uint16_t kEnvelopeMagic = 0x4346;              // bytes 'F' 'C' on the wire
inline constexpr std::size_t kEnvelopeHeaderBytes = kHeaderBytes + 8;  // + robot_id u32, peer_id u32
inline constexpr std::size_t kMaxEnvelopeBytes = kEnvelopeHeaderBytes + kMaxPayloadBytes + kTagBytes;

struct Envelope {
  Header header;               // sender_id: the sending node; seq and send_time_us as in a datagram
  std::uint32_t robot_id = 0;  // the robot the message is about
  std::uint32_t peer_id = 0;   // the operator a command comes from (0: none)
  Message message;
};

/// Encodes an envelope into `out` (at least kMaxEnvelopeBytes), tagged with the sending node's key.
/// Returns its length, or 0 when the message does not fit.
std::size_t encode_envelope(const Header& header, std::uint32_t robot_id, std::uint32_t peer_id,
                            const Message& message, const Key& key, std::span<std::uint8_t> out);

struct EnvelopeResult {
  Reject reject = Reject::none;
  Envelope envelope;
  [[nodiscard]] bool ok() const { return reject == Reject::none; }
};

/// Parses and authenticates one envelope. Only senders whose key has the role `server` may send one
/// (a robot's or an operator's key is `unknown_sender` here). No replay check (EnvelopeReceiver).
/// FrameFragment::data of the result views `bytes`.
EnvelopeResult decode_envelope(std::span<const std::uint8_t> bytes, const Keyring& keys);

/// decode_envelope, then a 64-message anti-replay window per sending node (as Receiver does for
/// datagrams); every reject counted by reason.
class EnvelopeReceiver {
 public:
  explicit EnvelopeReceiver(const Keyring& keys) : keys_(&keys) {}
  EnvelopeResult accept(std::span<const std::uint8_t> bytes);
  [[nodiscard]] std::uint64_t accepted() const { return accepted_; }
  [[nodiscard]] const std::array<std::uint64_t, kRejectReasons>& rejects() const { return rejects_; }

 private:
  const Keyring* keys_;
  std::map<std::uint32_t, ReplayWindow> windows_;
  std::uint64_t accepted_ = 0;
  std::array<std::uint64_t, kRejectReasons> rejects_{};
};

}  // namespace fogbot::protocol
