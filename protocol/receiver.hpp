#pragma once
// Authenticated, replay-protected intake of datagrams: decode, verify the tag, then the per-sender
// anti-replay window. Pure: the socket adapter hands it bytes and acts on the packets it returns.
#include <array>
#include <cstdint>
#include <map>

#include "protocol/codec.hpp"
#include "protocol/keys.hpp"
#include "protocol/replay_window.hpp"

namespace fogbot::protocol {

class Receiver {
 public:
  /// `keys` must outlive the receiver. One replay window per sender id that has a key, so the state is
  /// bounded by the keyring's size.
  explicit Receiver(const Keyring& keys) : keys_(&keys) {}

  /// Decodes, authenticates and replay-checks one datagram; counts every reject by reason.
  DecodeResult accept(std::span<const std::uint8_t> datagram);

  [[nodiscard]] std::uint64_t accepted() const { return accepted_; }
  [[nodiscard]] std::uint64_t rejected(Reject reason) const { return rejects_[static_cast<std::size_t>(reason)]; }
  [[nodiscard]] std::uint64_t rejected_total() const;
  [[nodiscard]] const std::array<std::uint64_t, kRejectReasons>& rejects() const { return rejects_; }

 private:
  const Keyring* keys_;
  std::map<std::uint32_t, ReplayWindow> windows_;
  std::uint64_t accepted_ = 0;
  std::array<std::uint64_t, kRejectReasons> rejects_{};
};

/// Stamps outgoing headers: the sender id and a strictly increasing sequence number. The sequence
/// starts at the wall-clock time in microseconds given at construction, so a restarted sender is never
/// mistaken for a replay by a receiver that still holds its old window.
class Sequencer {
 public:
  Sequencer(std::uint32_t sender_id, std::uint64_t first_seq) : sender_id_(sender_id), next_(first_seq) {}
  Header next(std::int64_t now_us) { return Header{MessageType::hello, sender_id_, next_++, now_us}; }
  [[nodiscard]] std::uint32_t sender_id() const { return sender_id_; }

 private:
  std::uint32_t sender_id_;
  std::uint64_t next_;
};

}  // namespace fogbot::protocol
