#pragma once
// The anti-replay sliding window of IPsec ESP (RFC 4303, section 3.4.3) and DTLS, 64 packets wide.
// Reordered packets inside the window are accepted once; duplicates and packets behind it are
// rejected. Callers update it only after the packet's tag has verified.
#include <cstdint>

#include "protocol/codec.hpp"

namespace fogbot::protocol {

class ReplayWindow {
 public:
  static constexpr std::uint64_t kWidth = 64;

  /// Would `seq` be accepted? Does not change the window.
  [[nodiscard]] Reject check(std::uint64_t seq) const;
  /// Checks and, when accepted, records `seq`.
  Reject accept(std::uint64_t seq);
  [[nodiscard]] std::uint64_t highest() const { return highest_; }

 private:
  bool started_ = false;
  std::uint64_t highest_ = 0;
  std::uint64_t bitmap_ = 0;  // bit i: highest_ - i was accepted
};

}  // namespace fogbot::protocol
