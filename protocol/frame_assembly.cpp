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
                            std::size_t max_data) {
  FrameFragment f;
  f.frame_id = info.frame_id;
  f.capture_time_us = info.capture_time_us;
  f.width_px = info.width_px;
  f.height_px = info.height_px;
  f.index = index;
  f.count = static_cast<std::uint16_t>(fragment_count(jpeg.size(), max_data));
  f.offset = static_cast<std::uint32_t>(index * max_data);
  f.total_bytes = static_cast<std::uint32_t>(jpeg.size());
  const std::size_t begin = std::min(jpeg.size(), static_cast<std::size_t>(f.offset));
  f.data = jpeg.subspan(begin, std::min(max_data, jpeg.size() - begin));
  return f;
}

FrameAssembler::FrameAssembler(const AssemblerConfig& config) : config_(config) {
  if (config.slots == 0 || config.slots > 16) throw std::invalid_argument("assembler slots must be 1..16");
  if (config.max_frame_bytes == 0 || config.max_frame_bytes > 8u * 1024 * 1024) {
    throw std::invalid_argument("assembler max_frame_bytes must be 1..8 MiB");
  }
  if (config.max_fragments == 0) throw std::invalid_argument("assembler max_fragments must be > 0");
  if (config.max_age_us <= 0) throw std::invalid_argument("assembler max_age_us must be > 0");
  slots_.resize(config.slots);
  for (auto& s : slots_) s.got.assign(config.max_fragments, false);
}

bool FrameAssembler::is_outdated(std::uint32_t frame_id) const {
  if (!have_completed_) return false;
  const std::int32_t d = serial_distance(frame_id, last_completed_id_);
  return d <= 0 && d > -kReorderFrames;
}

FrameAssembler::Slot& FrameAssembler::slot_for(const FrameFragment& fragment, std::int64_t now_us) {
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
  s.total_bytes = fragment.total_bytes;
  s.received_bytes = 0;
  s.received = 0;
  s.first_seen_us = now_us;
  s.data.resize(fragment.total_bytes);  // bounded by max_frame_bytes, checked by the caller
  std::fill(s.got.begin(), s.got.end(), false);
  return s;
}

FrameAssembler::Result FrameAssembler::add(const FrameFragment& fragment, std::int64_t now_us) {
  ++stats_.fragments;
  if (fragment.total_bytes > config_.max_frame_bytes || fragment.count > config_.max_fragments) {
    ++stats_.too_large;
    return Result::too_large;
  }
  if (fragment.count == 0 || fragment.index >= fragment.count || fragment.data.empty() ||
      static_cast<std::uint64_t>(fragment.offset) + fragment.data.size() > fragment.total_bytes) {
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
  Slot& s = slot_for(fragment, now_us);
  if (s.count != fragment.count || s.total_bytes != fragment.total_bytes ||
      s.info.capture_time_us != fragment.capture_time_us) {
    ++stats_.inconsistent;
    return Result::inconsistent;
  }
  if (s.got[fragment.index]) {
    ++stats_.duplicates;
    return Result::duplicate;
  }
  s.got[fragment.index] = true;
  ++s.received;
  s.received_bytes += static_cast<std::uint32_t>(fragment.data.size());
  std::memcpy(s.data.data() + fragment.offset, fragment.data.data(), fragment.data.size());
  if (s.received < s.count) return Result::incomplete;
  if (s.received_bytes != s.total_bytes) {  // overlapping fragments: a malformed frame
    s.used = false;
    ++stats_.inconsistent;
    return Result::inconsistent;
  }
  // Complete: it wins over every older frame still in flight.
  completed_info_ = s.info;
  completed_.swap(s.data);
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
  return Result::complete;
}

}  // namespace fogbot::protocol
