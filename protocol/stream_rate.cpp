#include "protocol/stream_rate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace fogbot::protocol {

void StreamRateMeter::on_datagram(std::size_t bytes, std::int64_t sent_us, std::int64_t arrival_us) {
  bytes_ += static_cast<std::uint32_t>(bytes);  // wraps at 2^32, as on the wire
  if (interval_count_ < kIntervalSamples) {
    sent_[interval_count_] = sent_us;
    delays_[interval_count_++] = arrival_us - sent_us;
  }
}

StreamRateReport StreamRateMeter::report() {
  const std::size_t n = interval_count_;
  if (n == 0) return StreamRateReport{bytes_, last_delay_us_};
  interval_count_ = 0;
  if (n >= 2) {
    // The spread: the jitter's, not the queue's. A queue that grows or drains within the interval is
    // a trend of the delay over the send times; the residuals of a least-squares line are the jitter.
    // Their mean absolute difference (Gini's: the sum over the sorted residuals of (2i - n + 1) x_i
    // over the n(n - 1)/2 pairs) is 2 sigma / sqrt(pi) for normal jitter of sigma whatever n, and
    // needs no order: a burst's fragments share their send time and arrive sorted by their delay.
    // Smoothed over 8 intervals, since the pairs of a few datagrams are noisy.
    double mean_t = 0, mean_d = 0;
    for (std::size_t i = 0; i < n; ++i) {
      mean_t += static_cast<double>(sent_[i] - sent_[0]);
      mean_d += static_cast<double>(delays_[i] - delays_[0]);
    }
    mean_t /= static_cast<double>(n);
    mean_d /= static_cast<double>(n);
    double var_t = 0, cov = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(sent_[i] - sent_[0]) - mean_t;
      var_t += t * t;
      cov += t * (static_cast<double>(delays_[i] - delays_[0]) - mean_d);
    }
    // A line through 3 leaves little of their jitter: the trend is taken from 4 datagrams on.
    const bool detrend = n >= 4 && var_t > 0;
    const double slope = detrend ? cov / var_t : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      residuals_[i] = static_cast<double>(delays_[i] - delays_[0]) - slope * (static_cast<double>(sent_[i] - sent_[0]) - mean_t);
    }
    std::sort(residuals_.begin(), residuals_.begin() + static_cast<std::ptrdiff_t>(n));
    double sum = 0;
    for (std::size_t i = 0; i < n; ++i) sum += (2.0 * static_cast<double>(i) + 1.0 - static_cast<double>(n)) * residuals_[i];
    const double mean_difference = sum / (static_cast<double>(n) * static_cast<double>(n - 1) / 2.0);
    // sqrt(pi) / 2; a fitted line takes one more degree of freedom than the mean: the residuals'
    // variance is (n - 2) / (n - 1) of the jitter's.
    const double dof = detrend ? std::sqrt(static_cast<double>(n - 1) / static_cast<double>(n - 2)) : 1.0;
    const double spread = mean_difference * 0.886227 * dof;
    spread_us_ = have_spread_ ? spread_us_ + (spread - spread_us_) / 8.0 : spread;
    have_spread_ = true;
  }
  std::sort(delays_.begin(), delays_.begin() + static_cast<std::ptrdiff_t>(n));
  const auto at = [&](std::size_t i) { return static_cast<double>(delays_[i]); };
  // The median, between the middle ranks: of 2 their mean, of 3 the middle one.
  const double median = n % 2 == 1 ? at(n / 2) : (at(n / 2 - 1) + at(n / 2)) / 2;
  // The standard error of a median of n normal samples is sqrt(pi / 2) x sigma / sqrt(n); the
  // baseline's intervals are judged with the spread as measured now, so that one from before the
  // spread was known (the stream's first, of a datagram or two) cannot set a floor for 10 s.
  const auto noise = [&](std::size_t count) {
    return kConfidence * 1.2533 * spread_us_ / std::sqrt(static_cast<double>(count));
  };
  medians_[next_] = {median, n};
  next_ = (next_ + 1) % kBaseIntervals;
  filled_ = std::min(filled_ + 1, kBaseIntervals);
  // The baseline is the kBaseRank-th lowest, not the lowest: a median of a few datagrams now and
  // then falls far below (one sent without its delay moves it a rank), and the lowest would keep
  // that for 10 s, every report of it over the threshold.
  std::array<double, kBaseIntervals> bases{};
  for (std::size_t i = 0; i < filled_; ++i) bases[i] = medians_[i].first + noise(medians_[i].second);
  // Fewer intervals, a lower rank: of up to 8 the lowest, of 9 to 16 the 2nd lowest.
  const std::size_t rank = std::min(kBaseRank - 1, (filled_ - 1) / 8);
  std::nth_element(bases.begin(), bases.begin() + static_cast<std::ptrdiff_t>(rank),
                   bases.begin() + static_cast<std::ptrdiff_t>(filled_));
  const double base = bases[rank];
  const double rise = std::clamp(median - noise(n) - base, 0.0, static_cast<double>(std::numeric_limits<std::uint32_t>::max()));
  last_delay_us_ = static_cast<std::uint32_t>(rise);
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
  if (!(start_increase >= increase && start_increase <= 2)) bad("start_increase must be in increase..2");
  if (!(app_limited_share >= 0 && app_limited_share <= 1)) bad("app_limited_share must be in [0, 1]");
  if (!(pacing_headroom >= 1 && pacing_headroom <= 8)) bad("pacing_headroom must be in [1, 8]");
  if (!(headroom_share >= 0 && headroom_share <= 1)) bad("headroom_share must be in [0, 1]");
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
  // The start ends at the first sign of a queue (a quarter of the threshold), before it is over-use;
  // any report may show it, the first too (a receiver whose meter knew the stream before).
  if (4 * static_cast<std::int64_t>(rate.queue_delay_us) >= config_.overuse_delay_us) starting_ = false;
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
  // The headroom, judged as the rate is: not on the first report, nor during the hold after a
  // decrease (a queue was there; the pacer stays at the rate until a report after the hold).
  queue_free_ = 4 * static_cast<std::int64_t>(rate.queue_delay_us) < config_.overuse_delay_us &&
                sent_kbps < config_.headroom_share * target_kbps_;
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
    target_kbps_ = std::min(config_.max_kbps, target_kbps_ * (starting_ ? config_.start_increase : config_.increase));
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
