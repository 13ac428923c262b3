#pragma once
// The anti-replay sliding window of IPsec ESP (RFC 4303, section 3.4.3) and DTLS, 1024 packets wide.
// Reordered packets inside the window are accepted once; duplicates and packets behind it are
// rejected. Callers update it only after the packet's tag has verified. The width is the reordering
// a camera stream meets: with parity, a robot sends about 300 datagrams a second, and under lte-bad
// (60 ms jitter, 2 % of datagrams skipping the 150 ms delay) datagrams arrive up to about 100
// places out of order; a 64-wide window refused 8 % of them as too_old (docs/camera.md). RFC 4303
// allows windows wider than its default of 64; 1024 bits are 128 bytes per sender.
#include <bitset>
#include <cstdint>

#include "protocol/codec.hpp"

namespace fogbot::protocol {

class ReplayWindow {
 public:
  static constexpr std::uint64_t kWidth = 1024;

  /// Would `seq` be accepted? Does not change the window.
  [[nodiscard]] Reject check(std::uint64_t seq) const;
  /// Checks and, when accepted, records `seq`.
  Reject accept(std::uint64_t seq);
  [[nodiscard]] std::uint64_t highest() const { return highest_; }

 private:
  bool started_ = false;
  std::uint64_t highest_ = 0;
  std::bitset<kWidth> bitmap_;  // bit i: highest_ - i was accepted
};

}  // namespace fogbot::protocol
