#include "protocol/receiver.hpp"

#include <numeric>

namespace fogbot::protocol {

DecodeResult Receiver::accept(std::span<const std::uint8_t> datagram) {
  DecodeResult result = decode(datagram, *keys_);
  if (result.ok()) {
    // Only now, after the tag verified, may the window move (RFC 4303 3.4.3).
    result.reject = windows_[result.packet.header.sender_id].accept(result.packet.header.seq);
  }
  if (result.ok()) {
    ++accepted_;
  } else {
    ++rejects_[static_cast<std::size_t>(result.reject)];
  }
  return result;
}

std::uint64_t Receiver::rejected_total() const {
  return std::accumulate(rejects_.begin(), rejects_.end(), std::uint64_t{0});
}

}  // namespace fogbot::protocol
