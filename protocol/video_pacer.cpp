#include "protocol/video_pacer.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::protocol {

void PacerConfig::validate() const {
  if (!(rate_kbps >= 0)) throw std::invalid_argument("pacer: rate_kbps must be >= 0");
  if (burst_us <= 0 || burst_us > 1'000'000) throw std::invalid_argument("pacer: burst_us must be in (0, 1 s]");
}

namespace {
const PacerConfig& validated(const PacerConfig& config) {
  config.validate();
  return config;
}
}  // namespace

VideoPacer::VideoPacer(const PacerConfig& config) : config_(validated(config)), rate_kbps_(config.rate_kbps) {
  tokens_ = burst_bytes();
}

double VideoPacer::burst_bytes() const {
  return std::max(static_cast<double>(kMaxDatagramBytes), rate_kbps_ * static_cast<double>(config_.burst_us) / 8000.0);
}

void VideoPacer::set_rate_kbps(double rate_kbps) {
  if (!(rate_kbps >= 0)) throw std::invalid_argument("pacer: rate_kbps must be >= 0");
  rate_kbps_ = rate_kbps;
}

void VideoPacer::refill(std::int64_t now_us) {
  const double burst = burst_bytes();
  if (last_us_ && now_us > *last_us_) {
    tokens_ = std::min(burst, tokens_ + static_cast<double>(now_us - *last_us_) * rate_kbps_ / 8000.0);
  }
  if (!last_us_ || now_us > *last_us_) last_us_ = now_us;
  if (rate_kbps_ <= 0) tokens_ = burst;
}

void VideoPacer::add_frame(std::span<const FrameFragment> fragments) {
  if (fragments.empty()) return;
  Frame frame;
  std::size_t bytes = 0;
  for (const FrameFragment& f : fragments) bytes += f.data.size();
  frame.storage.reserve(bytes);
  frame.fragments.reserve(fragments.size());
  for (const FrameFragment& f : fragments) frame.storage.insert(frame.storage.end(), f.data.begin(), f.data.end());
  std::size_t at = 0;
  for (const FrameFragment& f : fragments) {
    FrameFragment copy = f;
    copy.data = std::span<const std::uint8_t>(frame.storage.data() + at, f.data.size());
    at += f.data.size();
    frame.fragments.push_back(copy);
  }
  ++counts_.frames_queued;
  if (!current_) {
    current_ = std::move(frame);
  } else {
    if (next_) ++counts_.frames_replaced;
    next_ = std::move(frame);
  }
}

void VideoPacer::advance() {
  current_ = std::move(next_);
  next_.reset();
}

std::size_t VideoPacer::queued_bytes() const {
  std::size_t bytes = 0;
  for (const auto* frame : {&current_, &next_}) {
    if (!*frame) continue;
    for (std::size_t i = (*frame)->next; i < (*frame)->fragments.size(); ++i) {
      bytes += fragment_wire_bytes((*frame)->fragments[i]);
    }
  }
  return bytes;
}

}  // namespace fogbot::protocol
