#include "edge_agent/core/arrival_estimator.hpp"

#include <algorithm>
#include <cmath>

namespace fogbot::edge {
namespace {

// A send window is searched to this resolution (a 5 ms tick quantises far more).
constexpr double kResolutionUs = 25.0;
// The loss counts' long memory is never longer than this many slots.
constexpr double kMinLossGain = 1.0 / 1048576.0;

// EWMA gain that averages the first samples plainly (1/k) before settling at `gain`: an early
// estimate is the sample mean, not a mean dragged towards an arbitrary start.
double counted_gain(double gain, double samples) { return std::max(gain, 1.0 / std::max(1.0, samples)); }

// Decays the counts by (1 - gain) per slot over a batch of `slots` slots and adds the batch, each
// of its slots weighted by its own decay (the batch's mean weight, (1 - (1 - gain)^n) / (gain n), is
// 1 for a single slot), so a large batch counts as the same slots fed one by one.
void decay_and_add(double gain, uint64_t slots, uint64_t bursts, uint64_t losses, double& total,
                   double& total_bursts, double& total_losses) {
  const double n = static_cast<double>(slots);
  const double keep = std::exp(n * std::log1p(-std::min(gain, 1.0 - 1e-12)));
  const double weight = slots == 1 ? 1.0 : (1.0 - keep) / (gain * n);
  total = total * keep + n * weight;
  total_bursts = total_bursts * keep + static_cast<double>(bursts) * weight;
  total_losses = total_losses * keep + static_cast<double>(losses) * weight;
}

// Bursts per slot that followed an arrived packet.
double per_delivered_slot(double bursts, double slots, double losses) {
  return bursts / std::max(1.0, slots - losses);
}

}  // namespace

ArrivalEstimator::ArrivalEstimator(const AdaptiveConfig& config, Source source)
    : config_(config),
      bounds_(config.windows.at(static_cast<std::size_t>(source))),
      send_window_us_(config.windows.at(static_cast<std::size_t>(source)).initial_us) {
  config_.validate();
}

void ArrivalEstimator::on_delay_only(int64_t sent_us, int64_t arrival_us) {
  sample_delay(static_cast<double>(arrival_us - sent_us));
}

void ArrivalEstimator::on_resolved(uint64_t slots, uint64_t bursts, uint64_t burst_losses) {
  if (slots == 0) return;
  if (bursts > 0) burst_seen_ = true;
  decay_and_add(loss_gain(), slots, bursts, burst_losses, slots_, bursts_, burst_losses_);
  decay_and_add(config_.loss_gain_fast, slots, bursts, burst_losses, fast_slots_, fast_bursts_,
                fast_burst_losses_);
  resolved_slots_ += static_cast<double>(slots);
}

double ArrivalEstimator::loss_gain() const {
  if (!warm() || !(period_us_ > 0.0) || !(config_.loss_memory_us > 0.0)) return config_.loss_gain;
  return std::min(config_.loss_gain, std::max(period_us_ / config_.loss_memory_us, kMinLossGain));
}

double ArrivalEstimator::burst_start_probability() const {
  const double slow = per_delivered_slot(bursts_, slots_, burst_losses_);
  // The fast counts only speak when their burst count is beyond its own Poisson noise, so their
  // ups and downs on a steady link do not lengthen the window.
  const double fast_excess = fast_bursts_ - config_.fast_confidence_z * std::sqrt(fast_bursts_);
  const double fast = std::max(0.0, per_delivered_slot(fast_excess, fast_slots_, fast_burst_losses_));
  const double prior = config_.prior_burst_start * std::exp2(-resolved_slots_ / config_.prior_half_life_slots);
  return std::min(1.0, std::max({slow, fast, prior}));
}

uint64_t ArrivalEstimator::longest_burst_slots() const {
  if (!warm() || !(period_us_ > 0.0)) return config_.max_seq_gap;
  const double slots = std::floor(static_cast<double>(config_.outage_us) / period_us_);
  return std::max(config_.max_seq_gap, static_cast<uint64_t>(std::clamp(slots, 1.0, 1e6)));
}

double ArrivalEstimator::mean_burst_length() const {
  return (burst_losses_ + config_.prior_burst_length * config_.prior_burst_count) /
         (bursts_ + config_.prior_burst_count);
}

ArrivalModel ArrivalEstimator::model() const {
  ArrivalModel model;
  model.period_us = period_us_;
  model.delay_mean_us = delay_mean_us_;
  // The spread from a limited memory of samples is itself uncertain: it is widened by z / sqrt(n).
  const double in_memory = std::min(delay_samples_, 1.0 / config_.delay_gain);
  const double widen = 1.0 + config_.spread_confidence_z / std::sqrt(std::max(1.0, in_memory));
  model.spread_us =
      std::max(config_.min_spread_us, std::sqrt(delay_upper_variance_us2_ + period_variance_us2_) * widen);
  model.burst_start = burst_start_probability();
  // The continuation's Beta posterior: the prior counts as prior_burst_count bursts of
  // prior_burst_length; each burst seen adds its continuations (its length - 1) and its end.
  const double continued =
      burst_losses_ - bursts_ + (config_.prior_burst_length - 1.0) * config_.prior_burst_count;
  const double ended = bursts_ + config_.prior_burst_count;
  model.burst_continue = continued / (continued + ended);
  model.burst_continue_weight = continued + ended;
  return model;
}

void ArrivalEstimator::refresh() {
  const ArrivalModel now = model();
  const double per_packet =
      config_.false_stop_budget_per_s * config_.model_budget_fraction * period_us_ * 1e-6;
  // A window longer than initial_us is earned by losses seen, not by the prior: until the first loss
  // burst the pessimistic prior may keep the window at initial_us after the arrival (the paper's
  // 250 ms), no longer. From the send time that is initial_us plus the mean delay: a send window of
  // initial_us alone would stop a 150 ms link 100 ms after the arrival, sooner than the paper, on a
  // prior that no loss has confirmed yet. deadline_us() holds the arrival bound for every packet.
  const double high = burst_seen_ ? static_cast<double>(bounds_.ceiling_us)
                                  : std::clamp(static_cast<double>(bounds_.initial_us) + delay_mean_us_,
                                               static_cast<double>(bounds_.floor_us),
                                               static_cast<double>(bounds_.ceiling_us));
  const double low = std::min(high, (1.0 + config_.min_tolerated_losses) * period_us_);
  send_window_us_ = static_cast<int64_t>(std::llround(shortest_window_us(now, per_packet, low, high, kResolutionUs)));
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
  if (!warm()) return;
  // While the delay's memory is still filling the model moves most from packet to packet (the mean
  // and spread are sample means of few samples), so the send window follows every packet; after that
  // every refresh_packets packets.
  const bool filling = delay_samples_ < 1.0 / config_.delay_gain;
  if (!refreshed_ || filling || ++packets_since_refresh_ >= config_.refresh_packets) {
    refresh();
    refreshed_ = true;
    packets_since_refresh_ = 0;
  }
}

void ArrivalEstimator::sample_period(double sample_us) {
  if (period_samples_ == 0) {
    // A pessimistic start for the cadence spread (a quarter period), forgotten within ~50 samples.
    period_us_ = sample_us;
    period_variance_us2_ = (sample_us / 4.0) * (sample_us / 4.0);
    period_samples_ = 1;
    return;
  }
  if (sample_us > config_.outlier_factor * period_us_) {
    // A single long gap (a pause of the sender) is ignored; a run of them means the source really
    // became slower, so the estimate is re-seeded from the new cadence.
    if (++outliers_in_row_ < config_.outlier_reset) return;
    outliers_in_row_ = 0;
    period_us_ = sample_us;
    period_variance_us2_ = (sample_us / 4.0) * (sample_us / 4.0);
    return;
  }
  outliers_in_row_ = 0;
  // RFC 6298 order: the deviation uses the mean before this sample.
  const double deviation = sample_us - period_us_;
  period_variance_us2_ += config_.deviation_gain * (deviation * deviation - period_variance_us2_);
  period_us_ += config_.period_gain * deviation;
  if (period_samples_ < config_.warmup_samples) ++period_samples_;
}

void ArrivalEstimator::sample_delay(double sample_us) {
  delay_samples_ += 1.0;
  const double gain = counted_gain(config_.delay_gain, delay_samples_);
  const double deviation = sample_us - delay_mean_us_;
  if (delay_samples_ > 1.0) {
    // Upper semi-variance: only late packets can make a window expire, and early ones (a reordered
    // packet that skipped the queue) must not widen it. Twice the one-sided mean square, so that a
    // symmetric spread gives its variance.
    const double upper = deviation > 0.0 ? 2.0 * deviation * deviation : 0.0;
    delay_upper_variance_us2_ += gain * (upper - delay_upper_variance_us2_);
  }
  delay_mean_us_ += gain * deviation;
}

int64_t ArrivalEstimator::deadline_us(int64_t sent_us, int64_t arrival_us) const {
  if (!warm()) return arrival_us + bounds_.initial_us;
  return std::clamp(sent_us + send_window_us_, arrival_us + bounds_.floor_us, arrival_us + longest_window_us());
}

int64_t ArrivalEstimator::window_us() const {
  if (!warm()) return bounds_.initial_us;
  const int64_t window = send_window_us_ - static_cast<int64_t>(std::llround(delay_mean_us_));
  return std::clamp(window, bounds_.floor_us, longest_window_us());
}

int64_t ArrivalEstimator::longest_window_us() const {
  return burst_seen_ ? bounds_.ceiling_us : bounds_.initial_us;
}

}  // namespace fogbot::edge
