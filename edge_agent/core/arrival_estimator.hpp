#pragma once
// Adaptive liveness window of one source: "expected arrival + safety margin" (Chen, Toueg, Aguilera)
// with TCP's RTO estimators (RFC 6298: SRTT + 4 RTTVAR). It learns the sender's period from send
// times divided by sequence distance, so loss bursts never stretch it, and the delay spread from
// arrival minus send time, and how many consecutive losses to ride through from the loss bursts seen
// in the sequence numbers. See docs/edge_core.md for the choice and the numbers.

#include <algorithm>
#include <cstdint>

#include "edge_agent/core/config.hpp"

namespace fogbot::edge {

class ArrivalEstimator {
 public:
  /// Validates the configuration (throws std::invalid_argument).
  ArrivalEstimator(const AdaptiveConfig& config, Source source);

  /// Feeds one in-sequence packet: its send time on the edge clock, its arrival time and its distance
  /// in seq from the previous in-sequence packet (0 for the first). Samples across a gap wider than
  /// max_seq_gap, or spanning more than the source's ceiling (idle time), are not taken as periods.
  void on_packet(int64_t sent_us, int64_t arrival_us, uint64_t seq_gap);

  /// Feeds only the delay of a packet that is not applied (reordered or duplicated): late packets
  /// are exactly the delay spread's tail, so leaving them out would underestimate it.
  void on_delay_only(int64_t sent_us, int64_t arrival_us);

  /// Feeds packet slots whose fate became final (SequenceTracker's resolved counters, as deltas):
  /// `slots` slots, among them `bursts` loss bursts holding `burst_losses` lost slots.
  void on_resolved(uint64_t slots, uint64_t bursts, uint64_t burst_losses);

  /// The window applied after the latest packet, within the source's [floor_us, ceiling_us].
  int64_t window_us() const;

  bool warm() const { return period_samples_ >= config_.warmup_samples; }
  double period_us() const { return period_us_; }
  double period_dev_us() const { return period_dev_us_; }
  double delay_dev_us() const { return delay_dev_us_; }
  /// Probability that a packet slot starts a loss burst: the larger of a fast estimate (which starts
  /// from the pessimistic prior and forgets it within minutes) and a slow one (which starts at zero
  /// and remembers rare bursts for long).
  double burst_start_probability() const { return std::max(burst_start_, burst_start_slow_); }
  double mean_burst_length() const { return burst_length_; }
  /// L of the window formula (see AdaptiveConfig), from the current loss model.
  double tolerated_losses() const;

 private:
  void sample_period(double sample_us);
  void sample_delay(double sample_us);

  AdaptiveConfig config_;
  SourceWindowConfig bounds_;
  bool has_previous_ = false;
  int64_t previous_sent_us_ = 0;
  uint32_t period_samples_ = 0;
  uint32_t outliers_in_row_ = 0;
  double period_us_ = 0.0;
  double period_dev_us_ = 0.0;
  bool has_delay_ = false;
  double delay_us_ = 0.0;
  double delay_dev_us_ = 0.0;
  double burst_start_;
  double burst_start_slow_ = 0.0;
  double burst_length_;
};

}  // namespace fogbot::edge
