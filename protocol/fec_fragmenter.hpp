#pragma once
// Sends a camera frame as its data fragments followed by Reed-Solomon parity fragments
// (protocol/frame_fec.hpp), the one way the edge sends a frame with forward error correction. The
// receiver (protocol::FrameAssembler) recovers the frame from any `count` of its fragments. Pure.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "protocol/frame_assembly.hpp"
#include "protocol/frame_fec.hpp"

namespace fogbot::protocol {

/// Parity fragment `j` of a frame of `total_bytes` in `count` data fragments; its data views `shard`.
FrameFragment make_parity_fragment(const FrameInfo& info, std::uint32_t total_bytes, std::uint16_t count,
                                   std::uint8_t parity, std::uint8_t j, std::span<const std::uint8_t> shard);

/// What one frame cost: fragments handed over, and the bytes of parity among them.
struct FragmentsSent {
  std::size_t data = 0, parity = 0;
  std::size_t parity_bytes = 0;
};

/// Cuts frames into fragments and adds parity; keeps the parity buffer between frames.
class FecFragmenter {
 public:
  /// Hands every data fragment of `jpeg` to `send` in index order, then `parity` parity fragments
  /// (fewer when count + parity would exceed kMaxFecShards, none when parity is 0). Nothing is sent
  /// for an empty frame or one of more than kMaxFragmentsPerFrame fragments. The fragments' data
  /// views `jpeg` or this object's buffer, valid until the next call.
  template <typename Send>
  FragmentsSent send(const FrameInfo& info, std::span<const std::uint8_t> jpeg, std::uint8_t parity, Send&& send_one,
                     std::size_t max_data = kMaxFragmentDataBytes) {
    FragmentsSent sent;
    const std::size_t n = fragment_count(jpeg.size(), max_data);
    if (n == 0 || n > kMaxFragmentsPerFrame) return sent;
    const std::uint8_t m = parity_that_fits(n, parity);
    const std::size_t shard = std::min(max_data, jpeg.size());
    if (m > 0 && !encoder_.encode(jpeg, shard, m, parity_)) return sent;  // cannot fail: bounds checked above
    for (std::size_t i = 0; i < n; ++i) send_one(make_fragment(info, jpeg, static_cast<std::uint16_t>(i), max_data, m));
    for (std::uint8_t j = 0; j < m; ++j) {
      send_one(make_parity_fragment(info, static_cast<std::uint32_t>(jpeg.size()), static_cast<std::uint16_t>(n), m,
                                    j, std::span<const std::uint8_t>(parity_).subspan(j * shard, shard)));
    }
    sent.data = n;
    sent.parity = m;
    sent.parity_bytes = m * shard;
    return sent;
  }

 private:
  static std::uint8_t parity_that_fits(std::size_t data_fragments, std::uint8_t wanted);

  FecEncoder encoder_;
  std::vector<std::uint8_t> parity_;
};

}  // namespace fogbot::protocol
