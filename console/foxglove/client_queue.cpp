#include "console/foxglove/client_queue.hpp"

#include <stdexcept>

namespace fogbot::console {

void ClientQueueConfig::validate() const {
  if (max_frames < 4) throw std::invalid_argument("ClientQueueConfig: max_frames must be at least 4");
  if (max_bytes < 64 * 1024) throw std::invalid_argument("ClientQueueConfig: max_bytes must be at least 64 KiB");
  if (max_images < 1) throw std::invalid_argument("ClientQueueConfig: max_images must be at least 1");
  if (max_images >= max_frames) throw std::invalid_argument("ClientQueueConfig: max_images must be below max_frames");
}

ClientQueue::ClientQueue(ClientQueueConfig config) : config_(config) { config_.validate(); }

bool ClientQueue::over_bound(std::size_t extra_bytes) const {
  return frames_.size() + 1 > config_.max_frames || bytes_ + extra_bytes > config_.max_bytes;
}

bool ClientQueue::drop_oldest(FrameLane lane) {
  // The front is not ours to drop while it is being written.
  for (auto it = frames_.begin() + (writing_ ? 1 : 0); it != frames_.end(); ++it) {
    if (it->lane != lane) continue;
    bytes_ -= it->bytes();
    if (lane == FrameLane::image) {
      --images_;
      ++images_dropped_;
    } else {
      ++telemetry_dropped_;
    }
    frames_.erase(it);
    return true;
  }
  return false;
}

bool ClientQueue::push(OutgoingFrame frame) {
  const std::size_t size = frame.bytes();
  // The image being written does not count against max_images: it is already on its way.
  const std::size_t queued_images = images_ - (writing_ && frames_.front().lane == FrameLane::image ? 1 : 0);
  if (frame.lane == FrameLane::image && queued_images >= config_.max_images) drop_oldest(FrameLane::image);
  while (over_bound(size)) {
    if (drop_oldest(FrameLane::image)) continue;
    if (frame.lane == FrameLane::image) {
      ++images_dropped_;
      return false;
    }
    // Control frames go in over the bound: a connection has two, sent first.
    if (frame.lane == FrameLane::control) break;
    if (drop_oldest(FrameLane::telemetry)) continue;
    ++telemetry_dropped_;
    return false;
  }
  if (frame.lane == FrameLane::image) ++images_;
  bytes_ += size;
  frames_.push_back(std::move(frame));
  return true;
}

std::optional<OutgoingFrame> ClientQueue::begin_write(std::int64_t now_us) {
  if (writing_ || frames_.empty()) return std::nullopt;
  writing_ = true;
  write_started_us_ = now_us;
  return frames_.front();
}

void ClientQueue::end_write() {
  if (!writing_) return;
  writing_ = false;
  const OutgoingFrame& done = frames_.front();
  bytes_ -= done.bytes();
  if (done.lane == FrameLane::image) --images_;
  frames_.pop_front();
  ++written_;
}

}  // namespace fogbot::console
