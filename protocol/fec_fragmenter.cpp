#include "protocol/fec_fragmenter.hpp"

#include <algorithm>

namespace fogbot::protocol {

FrameFragment make_parity_fragment(const FrameInfo& info, std::uint32_t total_bytes, std::uint16_t count,
                                   std::uint8_t parity, std::uint8_t j, std::span<const std::uint8_t> shard) {
  FrameFragment f;
  f.frame_id = info.frame_id;
  f.capture_time_us = info.capture_time_us;
  f.width_px = info.width_px;
  f.height_px = info.height_px;
  f.index = static_cast<std::uint16_t>(count + j);
  f.count = count;
  f.parity = parity;
  f.offset = 0;
  f.total_bytes = total_bytes;
  f.data = shard;
  return f;
}

std::uint8_t FecFragmenter::parity_that_fits(std::size_t data_fragments, std::uint8_t wanted) {
  const std::size_t room = data_fragments < kMaxFecShards ? kMaxFecShards - data_fragments : 0;
  return static_cast<std::uint8_t>(std::min<std::size_t>({wanted, kMaxParityFragments, room}));
}

}  // namespace fogbot::protocol
