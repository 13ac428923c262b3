#include "protocol/stream_rate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fogbot::protocol {

void StreamRateMeter::on_datagram(std::size_t bytes, std::int64_t sent_us, std::int64_t arrival_us) {
  bytes_ += static_cast<std::uint32_t>(bytes);  // wraps at 2^32, as on the wire
  if (interval_count_ < kIntervalSamples) datagrams_[interval_count_++] = {sent_us, arrival_us - sent_us};
}

StreamRateReport StreamRateMeter::report() {
  const std::size_t n = interval_count_;
  if (n == 0) return StreamRateReport{bytes_, last_delay_us_};
  interval_count_ = 0;
  const auto first = datagrams_.begin(), last = datagrams_.begin() + static_cast<std::ptrdiff_t>(n);
  if (n >= 2) {
    // The spread from the datagrams' delay changes in the order they were sent: for independent
    // jitter of sigma, the difference of two is normal of sigma x sqrt(2), whose absolute value has
    // its median at 0.954 sigma. A queue moves little from one datagram to the next, a datagram sent
    // without its delay moves two differences, not the median. In sent order, since arrival sorts
    // them by their delay. Smoothed over 8 intervals, since a few differences are noisy.
    std::sort(first, last);
    for (std::size_t i = 1; i < n; ++i) {
      scratch_[i - 1] = static_cast<double>(std::abs(datagrams_[i].second - datagrams_[i - 1].second));
    }
    const double spread = quantile(n - 1, 0.5) / 0.954;
    spread_us_ = have_spread_ ? spread_us_ + (spread - spread_us_) / 8.0 : spread;
    have_spread_ = true;
  }
  for (std::size_t i = 0; i < n; ++i) scratch_[i] = static_cast<double>(datagrams_[i].second);
  const double median = quantile(n, 0.5);
  // The standard error of a median of n normal samples: sqrt(pi / 2) x sigma / sqrt(n).
  const double noise = kConfidence * 1.2533 * spread_us_ / std::sqrt(static_cast<double>(n));
  bases_[next_] = median + noise;
  next_ = (next_ + 1) % kBaseIntervals;
  filled_ = std::min(filled_ + 1, kBaseIntervals);
  const double base = *std::min_element(bases_.begin(), bases_.begin() + static_cast<std::ptrdiff_t>(filled_));
  const double rise = std::clamp(median - noise - base, 0.0, static_cast<double>(std::numeric_limits<std::uint32_t>::max()));
  last_delay_us_ = static_cast<std::uint32_t>(rise);
  return StreamRateReport{bytes_, last_delay_us_};
}

double StreamRateMeter::quantile(std::size_t count, double q) {
  // Between the nearest ranks: the median of 2 is their mean, of 3 the middle one.
  const auto first = scratch_.begin(), last = scratch_.begin() + static_cast<std::ptrdiff_t>(count);
  std::sort(first, last);
  const double rank = q * static_cast<double>(count - 1);
  const auto below = static_cast<std::size_t>(rank);
  if (below + 1 >= count) return scratch_[below];
  return scratch_[below] + (rank - static_cast<double>(below)) * (scratch_[below + 1] - scratch_[below]);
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
