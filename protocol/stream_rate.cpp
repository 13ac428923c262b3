#include "protocol/stream_rate.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace fogbot::protocol {

void StreamRateMeter::on_datagram(std::size_t bytes, std::int64_t sent_us, std::int64_t arrival_us) {
  bytes_ += static_cast<std::uint32_t>(bytes);  // wraps at 2^32, as on the wire
  std::int64_t delay = arrival_us - sent_us;
  const std::size_t kept = std::min(interval_count_, kLowest);
  // Insert into the ascending list of the lowest, dropping the highest when it is full.
  for (std::size_t i = 0; i < kept; ++i) {
    if (delay < lowest_[i]) std::swap(delay, lowest_[i]);
  }
  if (kept < kLowest) lowest_[kept] = delay;
  ++interval_count_;
}

StreamRateReport StreamRateMeter::report() {
  if (interval_count_ > 0) {
    const std::int64_t interval_delay = lowest_[interval_count_ >= kLowest ? kLowest - 1 : 0];
    mins_[next_] = interval_delay;
    next_ = (next_ + 1) % kBaseIntervals;
    filled_ = std::min(filled_ + 1, kBaseIntervals);
    const std::int64_t base = *std::min_element(mins_.begin(), mins_.begin() + static_cast<std::ptrdiff_t>(filled_));
    const std::int64_t rise = std::clamp<std::int64_t>(interval_delay - base, 0, std::numeric_limits<std::uint32_t>::max());
    last_delay_us_ = static_cast<std::uint32_t>(rise);
    interval_count_ = 0;
  }
  return StreamRateReport{bytes_, last_delay_us_};
}

void RateControlConfig::validate() const {
  const auto bad = [](const std::string& field) { throw std::invalid_argument("rate control: " + field); };
  if (!(min_kbps > 0)) bad("min_kbps must be > 0");
  if (!(max_kbps >= min_kbps)) bad("max_kbps must be >= min_kbps");
  if (!(start_kbps >= min_kbps && start_kbps <= max_kbps)) bad("start_kbps must be within min_kbps..max_kbps");
  if (overuse_delay_us <= 0) bad("overuse_delay_us must be > 0");
  if (overuse_reports < 1 || overuse_reports > 20) bad("overuse_reports must be in 1..20");
  if (!(decrease > 0 && decrease < 1)) bad("decrease must be in (0, 1)");
  if (!(increase > 1 && increase <= 2)) bad("increase must be in (1, 2]");
  if (!(app_limited_share >= 0 && app_limited_share <= 1)) bad("app_limited_share must be in [0, 1]");
}

namespace {
const RateControlConfig& validated(const RateControlConfig& config) {
  config.validate();
  return config;
}
}  // namespace

RateController::RateController(const RateControlConfig& config)
    : config_(validated(config)), target_kbps_(config.start_kbps) {}

void RateController::on_feedback(const CameraFeedback& report, std::int64_t receiver_time_us, double sent_kbps) {
  if (!report.rate) return;
  const StreamRateReport& rate = *report.rate;
  queue_delay_us_ = rate.queue_delay_us;
  const auto last = last_;
  last_ = std::make_pair(rate.bytes_received, receiver_time_us);
  if (!last) return;
  const std::int64_t dt_us = receiver_time_us - last->second;
  // Reports out of order, or a receiver that started over (a restart, another relay node): the next
  // pair of reports measures again.
  if (dt_us <= 0 || dt_us > 5'000'000) return;
  const std::uint32_t bytes = rate.bytes_received - last->first;  // modulo 2^32
  received_kbps_ = static_cast<double>(bytes) * 8000.0 / static_cast<double>(dt_us);
  if (hold_ > 0) {
    --hold_;
    return;
  }
  over_ = rate.queue_delay_us > config_.overuse_delay_us ? over_ + 1 : 0;
  if (over_ >= config_.overuse_reports) {
    // Over-use: below what the link delivered, so the queue drains; then wait two reports (500 ms)
    // for it to drain before judging again.
    const double queue_s = static_cast<double>(rate.queue_delay_us) * 1e-6;
    target_kbps_ = std::clamp(std::min(target_kbps_, (config_.decrease - queue_s) * received_kbps_), config_.min_kbps,
                              config_.max_kbps);
    ++decreases_;
    hold_ = 2;
    over_ = 0;
  } else if (2 * static_cast<std::int64_t>(rate.queue_delay_us) < config_.overuse_delay_us &&
             sent_kbps >= config_.app_limited_share * target_kbps_) {
    target_kbps_ = std::min(config_.max_kbps, target_kbps_ * config_.increase);
  }
}

void QualityConfig::validate() const {
  if (min_quality < 1 || min_quality > 100) throw std::invalid_argument("quality: min_quality must be in 1..100");
  if (max_quality < min_quality || max_quality > 100) {
    throw std::invalid_argument("quality: max_quality must be in min_quality..100");
  }
}

int next_jpeg_quality(int quality, std::size_t last_frame_bytes, double target_kbps, double frame_rate_hz,
                      const QualityConfig& config) {
  if (!(target_kbps > 0) || !(frame_rate_hz > 0)) return std::clamp(quality, config.min_quality, config.max_quality);
  const double share_bytes = target_kbps * 1000.0 / 8.0 / frame_rate_hz;
  const double bytes = static_cast<double>(last_frame_bytes);
  if (bytes > 1.2 * share_bytes) {
    quality -= 10;
  } else if (bytes < 0.6 * share_bytes) {
    quality += 5;
  }
  return std::clamp(quality, config.min_quality, config.max_quality);
}

}  // namespace fogbot::protocol
