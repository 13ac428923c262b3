#include "protocol/frame_assembly.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace fogbot::protocol {
namespace {
// Frame ids are compared as serial numbers (RFC 1982): a frame is outdated if it is up to this many
// frames behind the newest completed one. Further back means the sender restarted its count.
constexpr std::int32_t kReorderFrames = 1000;

std::int32_t serial_distance(std::uint32_t a, std::uint32_t b) { return static_cast<std::int32_t>(a - b); }
}  // namespace

std::size_t fragment_count(std::size_t bytes, std::size_t max_data) {
  return (bytes + max_data - 1) / max_data;
}

FrameFragment make_fragment(const FrameInfo& info, std::span<const std::uint8_t> jpeg, std::uint16_t index,
                            std::size_t max_data, std::uint8_t parity) {
  FrameFragment f;
  f.frame_id = info.frame_id;
  f.capture_time_us = info.capture_time_us;
  f.width_px = info.width_px;
  f.height_px = info.height_px;
  f.index = index;
  f.count = static_cast<std::uint16_t>(fragment_count(jpeg.size(), max_data));
  f.parity = parity;
  f.offset = static_cast<std::uint32_t>(index * max_data);
  f.total_bytes = static_cast<std::uint32_t>(jpeg.size());
  const std::size_t begin = std::min(jpeg.size(), static_cast<std::size_t>(f.offset));
  f.data = jpeg.subspan(begin, std::min(max_data, jpeg.size() - begin));
  return f;
}

std::uint32_t shard_bytes_of(const FrameFragment& f) {
  if (f.count == 0 || f.data.empty()) return 0;
  const auto size = static_cast<std::uint64_t>(f.data.size());
  std::uint64_t shard = 0;
  if (f.index >= f.count) {  // parity: one whole shard
    if (f.offset != 0) return 0;
    shard = size;
  } else if (f.index + 1 < f.count) {  // a full data shard at its place
    if (f.offset != f.index * size) return 0;
    shard = size;
  } else {  // the last data shard ends the frame and may be short
    if (static_cast<std::uint64_t>(f.offset) + size != f.total_bytes) return 0;
    if (f.count == 1) {
      shard = size;
    } else {
      if (f.offset % (f.count - 1u) != 0) return 0;
      shard = f.offset / (f.count - 1u);
      if (size > shard) return 0;
    }
  }
  // count shards hold the frame, count - 1 do not.
  if (shard == 0 || shard * f.count < f.total_bytes || shard * (f.count - 1u) >= f.total_bytes) return 0;
  return static_cast<std::uint32_t>(shard);
}

FrameAssembler::FrameAssembler(const AssemblerConfig& config) : config_(config) {
  if (config.slots == 0 || config.slots > 16) throw std::invalid_argument("assembler slots must be 1..16");
  if (config.max_frame_bytes == 0 || config.max_frame_bytes > 8u * 1024 * 1024) {
    throw std::invalid_argument("assembler max_frame_bytes must be 1..8 MiB");
  }
  if (config.max_fragments == 0) throw std::invalid_argument("assembler max_fragments must be > 0");
  if (config.max_age_us <= 0) throw std::invalid_argument("assembler max_age_us must be > 0");
  slots_.resize(config.slots);
  for (auto& s : slots_) s.got.assign(static_cast<std::size_t>(config.max_fragments) + kMaxParityFragments, false);
}

bool FrameAssembler::is_outdated(std::uint32_t frame_id) const {
  if (!have_completed_) return false;
  const std::int32_t d = serial_distance(frame_id, last_completed_id_);
  return d <= 0 && d > -kReorderFrames;
}

FrameAssembler::Slot& FrameAssembler::slot_for(const FrameFragment& fragment, std::uint32_t shard_bytes,
                                                std::int64_t now_us) {
  for (auto& s : slots_) {
    if (s.used && s.info.frame_id == fragment.frame_id) return s;
  }
  // A new frame: take a free slot, else evict the oldest incomplete frame.
  Slot* chosen = nullptr;
  for (auto& s : slots_) {
    if (!s.used) {
      chosen = &s;
      break;
    }
    if (chosen == nullptr || serial_distance(s.info.frame_id, chosen->info.frame_id) < 0) chosen = &s;
  }
  if (chosen->used) ++stats_.evicted_incomplete;
  Slot& s = *chosen;
  s.used = true;
  s.info = FrameInfo{fragment.frame_id, fragment.capture_time_us, fragment.width_px, fragment.height_px};
  s.count = fragment.count;
  s.parity = fragment.parity;
  s.shard_bytes = shard_bytes;
  s.total_bytes = fragment.total_bytes;
  s.received_bytes = 0;
  s.received = 0;
  s.received_parity = 0;
  s.first_seen_us = now_us;
  if (s.parity > 0) {
    // Zeroed: the padding of the last data shard is part of the code word. Bounded: count <=
    // max_fragments and shard_bytes <= one datagram's payload.
    s.data.assign(static_cast<std::size_t>(s.count) * shard_bytes, 0);
    s.parity_data.resize(static_cast<std::size_t>(s.parity) * shard_bytes);
  } else {
    s.data.resize(fragment.total_bytes);  // bounded by max_frame_bytes, checked by the caller
  }
  std::fill(s.got.begin(), s.got.end(), false);
  return s;
}

FrameAssembler::Result FrameAssembler::add(const FrameFragment& fragment, std::int64_t now_us) {
  ++stats_.fragments;
  if (fragment.total_bytes > config_.max_frame_bytes || fragment.count > config_.max_fragments) {
    ++stats_.too_large;
    return Result::too_large;
  }
  const bool is_parity = fragment.index >= fragment.count;
  const std::uint32_t shard_bytes = fragment.parity > 0 ? shard_bytes_of(fragment) : 0;
  if (fragment.count == 0 || fragment.data.empty() || fragment.parity > kMaxParityFragments ||
      static_cast<std::size_t>(fragment.count) + fragment.parity > kMaxFecShards ||
      fragment.index >= fragment.count + fragment.parity || (fragment.parity > 0 && shard_bytes == 0) ||
      (!is_parity && static_cast<std::uint64_t>(fragment.offset) + fragment.data.size() > fragment.total_bytes)) {
    ++stats_.inconsistent;
    return Result::inconsistent;
  }
  if (is_outdated(fragment.frame_id)) {
    ++stats_.outdated;
    return Result::outdated;
  }
  for (auto& s : slots_) {  // age out frames that will never complete
    if (s.used && now_us - s.first_seen_us > config_.max_age_us) {
      s.used = false;
      ++stats_.evicted_incomplete;
    }
  }
  Slot& s = slot_for(fragment, shard_bytes, now_us);
  if (s.count != fragment.count || s.total_bytes != fragment.total_bytes || s.parity != fragment.parity ||
      s.shard_bytes != shard_bytes || s.info.capture_time_us != fragment.capture_time_us) {
    ++stats_.inconsistent;
    return Result::inconsistent;
  }
  if (s.got[fragment.index]) {
    ++stats_.duplicates;
    return Result::duplicate;
  }
  s.got[fragment.index] = true;
  if (is_parity) {
    ++s.received_parity;
    ++stats_.parity_fragments;
    const std::size_t at = static_cast<std::size_t>(fragment.index - fragment.count) * s.shard_bytes;
    std::memcpy(s.parity_data.data() + at, fragment.data.data(), fragment.data.size());
  } else {
    ++s.received;
    s.received_bytes += static_cast<std::uint32_t>(fragment.data.size());
    std::memcpy(s.data.data() + fragment.offset, fragment.data.data(), fragment.data.size());
  }
  if (s.received == s.count) {
    if (s.received_bytes != s.total_bytes) {  // overlapping fragments: a malformed frame
      s.used = false;
      ++stats_.inconsistent;
      return Result::inconsistent;
    }
    return complete(s, false);
  }
  if (s.parity == 0 || s.received + s.received_parity < s.count) return Result::incomplete;
  if (!recover(s)) {
    s.used = false;
    ++stats_.recovery_failed;
    return Result::inconsistent;
  }
  return complete(s, true);
}

bool FrameAssembler::recover(Slot& s) {
  const std::size_t k = s.count, m = s.parity;
  for (std::size_t i = 0; i < k + m; ++i) {
    shards_[i] = i < k ? s.data.data() + i * s.shard_bytes : s.parity_data.data() + (i - k) * s.shard_bytes;
    present_[i] = s.got[i];
  }
  return decoder_.recover(k, m, s.shard_bytes, std::span<std::uint8_t* const>(shards_.data(), k + m),
                          std::span<const bool>(present_.data(), k + m));
}

FrameAssembler::Result FrameAssembler::complete(Slot& s, bool recovered) {
  // It wins over every older frame still in flight.
  completed_info_ = s.info;
  completed_.swap(s.data);
  completed_bytes_ = s.total_bytes;
  completed_recovered_ = recovered;
  s.used = false;
  have_completed_ = true;
  last_completed_id_ = completed_info_.frame_id;
  for (auto& other : slots_) {
    if (other.used && serial_distance(other.info.frame_id, last_completed_id_) < 0) {
      other.used = false;
      ++stats_.evicted_incomplete;
    }
  }
  ++stats_.completed;
  if (recovered) ++stats_.recovered;
  return Result::complete;
}

}  // namespace fogbot::protocol
