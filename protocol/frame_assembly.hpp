#pragma once
// Camera frames as JPEG fragments: splitting a frame into datagram-sized fragments, and reassembling
// them with bounded buffers. Incomplete frames are evicted when newer ones complete or when they age
// out; outdated fragments are dropped: the newest frame wins, so latency never builds up. A frame
// sent with Reed-Solomon parity fragments (protocol/frame_fec.hpp) is recovered from any `count` of
// its `count + parity` fragments. Pure.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "protocol/frame_fec.hpp"
#include "protocol/messages.hpp"

namespace fogbot::protocol {

/// The largest fragment payload that fits one datagram with its fragment fields.
inline constexpr std::size_t kMaxFragmentDataBytes = kMaxPayloadBytes - 30;  // 30 bytes of fragment fields

/// The most fragments one frame may have: senders do not send a larger frame, receivers refuse one.
inline constexpr std::uint16_t kMaxFragmentsPerFrame = 256;

struct FrameInfo {
  std::uint32_t frame_id = 0;
  std::int64_t capture_time_us = 0;
  std::uint16_t width_px = 0;
  std::uint16_t height_px = 0;
};

/// How many fragments a frame of `bytes` needs (0 when it is empty).
std::size_t fragment_count(std::size_t bytes, std::size_t max_data = kMaxFragmentDataBytes);
/// Data fragment `index` of `jpeg`, of a frame sent with `parity` parity fragments; its data views `jpeg`.
FrameFragment make_fragment(const FrameInfo& info, std::span<const std::uint8_t> jpeg, std::uint16_t index,
                            std::size_t max_data = kMaxFragmentDataBytes, std::uint8_t parity = 0);
/// The shard size of a frame sent with parity: every data fragment but the last has this many bytes.
/// 0 when the fragment's fields do not describe one shard size (a malformed fragment).
std::uint32_t shard_bytes_of(const FrameFragment& fragment);

/// Hands every fragment of `jpeg` to `send` in index order (each one's data views `jpeg`), the one
/// way every program sends a frame. Returns how many it handed over: 0 for an empty frame or one of
/// more than kMaxFragmentsPerFrame fragments, which is not sent at all.
template <typename Send>
std::size_t for_each_fragment(const FrameInfo& info, std::span<const std::uint8_t> jpeg, Send&& send,
                              std::size_t max_data = kMaxFragmentDataBytes) {
  const std::size_t n = fragment_count(jpeg.size(), max_data);
  if (n == 0 || n > kMaxFragmentsPerFrame) return 0;
  for (std::size_t i = 0; i < n; ++i) send(make_fragment(info, jpeg, static_cast<std::uint16_t>(i), max_data));
  return n;
}

struct AssemblerConfig {
  // Frames in flight at once. A frame's fragments leave together but arrive spread by the path's
  // jitter: under lte-bad (60 ms normal jitter per datagram) over +-3 sigma, i.e. six 15 Hz frames
  // overlap. With 3 slots most frames were evicted before their last fragment arrived: 27.7 % arrived
  // whole against 61.7 % with 8 (fogbot-bench-frames; the rest is loss). Memory: slots * frame size.
  std::size_t slots = 8;
  std::size_t max_frame_bytes = 256 * 1024;  // bigger frames are rejected
  std::uint16_t max_fragments = kMaxFragmentsPerFrame;
  std::int64_t max_age_us = 1'000'000;       // an incomplete frame older than this is dropped
};

class FrameAssembler {
 public:
  enum class Result : std::uint8_t { incomplete, complete, duplicate, outdated, inconsistent, too_large };
  /// completed counts recovered frames too; parity_fragments counts the parity fragments taken.
  struct Stats {
    std::uint64_t fragments = 0, completed = 0, recovered = 0, evicted_incomplete = 0, outdated = 0, duplicates = 0,
                  inconsistent = 0, too_large = 0, parity_fragments = 0, recovery_failed = 0;
  };
  struct Frame {
    FrameInfo info;
    std::span<const std::uint8_t> bytes;  // valid until the next add() that completes a frame
    bool recovered = false;               // made whole from parity
  };

  explicit FrameAssembler(const AssemblerConfig& config);  // throws std::invalid_argument

  Result add(const FrameFragment& fragment, std::int64_t now_us);
  /// The frame the last `complete` result assembled.
  [[nodiscard]] Frame frame() const {
    return Frame{completed_info_, std::span<const std::uint8_t>(completed_.data(), completed_bytes_), completed_recovered_};
  }
  [[nodiscard]] const Stats& stats() const { return stats_; }

 private:
  struct Slot {
    bool used = false;
    FrameInfo info;
    std::uint16_t count = 0;
    std::uint8_t parity = 0;
    std::uint32_t shard_bytes = 0;  // frames with parity only
    std::uint32_t total_bytes = 0;
    std::uint32_t received_bytes = 0;
    std::uint16_t received = 0;         // data fragments
    std::uint16_t received_parity = 0;  // parity fragments
    std::int64_t first_seen_us = 0;
    std::vector<std::uint8_t> data;         // count * shard_bytes with parity, else total_bytes
    std::vector<std::uint8_t> parity_data;  // parity * shard_bytes
    std::vector<bool> got;                  // data fragments, then parity fragments
  };
  [[nodiscard]] bool is_outdated(std::uint32_t frame_id) const;
  Slot& slot_for(const FrameFragment& fragment, std::uint32_t shard_bytes, std::int64_t now_us);
  /// Rebuilds the slot's missing data from parity; false if the decoder refused.
  bool recover(Slot& s);
  Result complete(Slot& s, bool recovered);

  AssemblerConfig config_;
  std::vector<Slot> slots_;
  bool have_completed_ = false;
  std::uint32_t last_completed_id_ = 0;
  FrameInfo completed_info_;
  std::vector<std::uint8_t> completed_;
  std::size_t completed_bytes_ = 0;
  bool completed_recovered_ = false;
  FecDecoder decoder_;
  std::array<std::uint8_t*, kMaxFecShards> shards_{};
  std::array<bool, kMaxFecShards> present_{};
  Stats stats_;
};

}  // namespace fogbot::protocol
