#include "edge_agent/core/arrival_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace fogbot::edge {

ArrivalEstimator::ArrivalEstimator(const AdaptiveConfig& config, Source source)
    : config_(config),
      bounds_(config.windows.at(static_cast<std::size_t>(source))),
      burst_start_(config.prior_burst_start),
      burst_length_(config.prior_burst_length) {
  config_.validate();
}

void ArrivalEstimator::on_delay_only(int64_t sent_us, int64_t arrival_us) {
  sample_delay(static_cast<double>(arrival_us - sent_us));
}

void ArrivalEstimator::on_resolved(uint64_t slots, uint64_t bursts, uint64_t burst_losses) {
  if (slots == 0) return;
  const double n = static_cast<double>(slots);
  const double b = static_cast<double>(bursts);
  // Per slot: decay, plus the gain once for each slot that started a burst.
  burst_start_ = burst_start_ * std::pow(1.0 - config_.loss_gain, n) + config_.loss_gain * b;
  burst_start_slow_ = burst_start_slow_ * std::pow(1.0 - config_.loss_gain_slow, n) + config_.loss_gain_slow * b;
  burst_start_ = std::min(burst_start_, 1.0);
  burst_start_slow_ = std::min(burst_start_slow_, 1.0);
  if (bursts > 0) {
    const double mean = static_cast<double>(burst_losses) / b;
    const double weight = 1.0 - std::pow(1.0 - config_.burst_gain, b);
    burst_length_ += weight * (mean - burst_length_);
  }
}

double ArrivalEstimator::tolerated_losses() const {
  const double low = config_.min_tolerated_losses;
  const double high = config_.max_tolerated_losses;
  if (!(period_us_ > 0.0)) return high;
  const double bursts_per_s = burst_start_probability() * 1e6 / period_us_;
  if (bursts_per_s <= config_.false_stop_budget_per_s) return low;
  // Geometric burst lengths: P(burst > L) = q^L with q = 1 - 1 / mean.
  const double q = 1.0 - 1.0 / std::max(1.0, burst_length_);
  if (q <= 0.0) return std::max(low, 1.0);
  const double needed = std::log(config_.false_stop_budget_per_s / bursts_per_s) / std::log(q);
  return std::clamp(needed, low, high);
}

void ArrivalEstimator::on_packet(int64_t sent_us, int64_t arrival_us, uint64_t seq_gap) {
  sample_delay(static_cast<double>(arrival_us - sent_us));
  if (has_previous_ && seq_gap >= 1 && seq_gap <= config_.max_seq_gap && sent_us >= previous_sent_us_) {
    const int64_t span_us = sent_us - previous_sent_us_;
    // Idle time between two holds is not a period: spans over the ceiling are never sampled.
    if (span_us <= bounds_.ceiling_us) {
      sample_period(static_cast<double>(span_us) / static_cast<double>(seq_gap));
    }
  }
  has_previous_ = true;
  previous_sent_us_ = sent_us;
}

void ArrivalEstimator::sample_period(double sample_us) {
  if (period_samples_ == 0) {
    period_us_ = sample_us;
    period_dev_us_ = sample_us / 4.0;
    period_samples_ = 1;
    return;
  }
  if (sample_us > config_.outlier_factor * period_us_) {
    // A single long gap (a pause of the sender) is ignored; a run of them means the source really
    // became slower, so the estimate is re-seeded from the new cadence.
    if (++outliers_in_row_ < config_.outlier_reset) return;
    outliers_in_row_ = 0;
    period_us_ = sample_us;
    period_dev_us_ = sample_us / 4.0;
    return;
  }
  outliers_in_row_ = 0;
  // RFC 6298 order: the deviation uses the mean before this sample.
  period_dev_us_ += config_.deviation_gain * (std::abs(sample_us - period_us_) - period_dev_us_);
  period_us_ += config_.period_gain * (sample_us - period_us_);
  if (period_samples_ < config_.warmup_samples) ++period_samples_;
}

void ArrivalEstimator::sample_delay(double sample_us) {
  if (!has_delay_) {
    has_delay_ = true;
    delay_us_ = sample_us;
    delay_dev_us_ = 0.0;
    return;
  }
  delay_dev_us_ += config_.deviation_gain * (std::abs(sample_us - delay_us_) - delay_dev_us_);
  delay_us_ += config_.period_gain * (sample_us - delay_us_);
}

int64_t ArrivalEstimator::window_us() const {
  if (!warm()) return bounds_.initial_us;
  const double nominal = (1.0 + tolerated_losses() + config_.guard_periods) * period_us_ +
                         config_.margin_k * (period_dev_us_ + delay_dev_us_);
  const double low = std::max(config_.min_periods * period_us_, static_cast<double>(bounds_.floor_us));
  const double high = std::min(config_.max_periods * period_us_, static_cast<double>(bounds_.ceiling_us));
  // When the period is so long that even min_periods exceeds the ceiling, the ceiling wins: the
  // source bounds are the safety limit.
  const double window = std::min(std::max(nominal, low), std::max(high, static_cast<double>(bounds_.floor_us)));
  const double bounded = std::clamp(window, static_cast<double>(bounds_.floor_us),
                                    static_cast<double>(bounds_.ceiling_us));
  return static_cast<int64_t>(std::llround(bounded));
}

}  // namespace fogbot::edge
