#pragma once
// Adaptive liveness window of one source. It learns the sender's period (send times divided by
// sequence distance, so loss bursts never stretch it), the delay's mean and upper spread (arrival
// minus send time), and a two-state loss chain from the loss bursts seen in the sequence numbers;
// from these it chooses the send window: the shortest time after a packet's send time within which a
// later packet arrives often enough that the modelled false stops stay within the budget
// (false_stop_model.hpp). A deadline counts from the send time, so a late packet buys less time and
// an early one no more than the window; it is kept within [floor, ceiling] of the arrival. A deadline
// more than initial_us after the arrival needs a loss burst seen: the prior alone never takes it past
// the paper's.
// See docs/edge_core.md for the choice and the numbers.

#include <cstdint>

#include "edge_agent/core/config.hpp"
#include "edge_agent/core/false_stop_model.hpp"

namespace fogbot::edge {

class ArrivalEstimator {
 public:
  /// Validates the configuration (throws std::invalid_argument).
  ArrivalEstimator(const AdaptiveConfig& config, Source source);

  /// Feeds one in-sequence packet: its send time on the edge clock, its arrival time and its distance
  /// in seq from the previous in-sequence packet (0 for the first). Samples across a gap wider than
  /// max_seq_gap, or spanning more than the source's ceiling (idle time), are not taken as periods.
  /// The send window is recomputed when it warms up, at every packet while the delay's memory fills
  /// (1 / delay_gain samples), then every refresh_packets packets.
  void on_packet(int64_t sent_us, int64_t arrival_us, uint64_t seq_gap);

  /// Feeds only the delay of a packet that is not applied (reordered or duplicated): late packets
  /// are exactly the delay spread's tail, so leaving them out would underestimate it.
  void on_delay_only(int64_t sent_us, int64_t arrival_us);

  /// Feeds packet slots whose fate became final (SequenceTracker's resolved counters, as deltas):
  /// `slots` slots, among them `bursts` loss bursts holding `burst_losses` lost slots.
  void on_resolved(uint64_t slots, uint64_t bursts, uint64_t burst_losses);

  /// The deadline after an accepted packet sent at sent_us that arrived at arrival_us: sent_us plus
  /// the send window, kept within [arrival + floor, arrival + longest_window_us()]; arrival +
  /// initial_us until warm.
  int64_t deadline_us(int64_t sent_us, int64_t arrival_us) const;

  /// The window after a packet of mean delay (send window minus mean delay, within [floor,
  /// longest_window_us()]); initial_us until warm.
  int64_t window_us() const;
  /// The longest a deadline may lie after its packet's arrival: initial_us (the paper's window)
  /// until a loss burst has been seen, the ceiling after.
  int64_t longest_window_us() const;
  /// The model's send window: at most initial_us plus the mean delay until a loss burst has been
  /// seen, at most the ceiling after; initial_us until warm.
  int64_t send_window_us() const { return send_window_us_; }

  bool warm() const { return period_samples_ >= config_.warmup_samples; }
  double period_us() const { return period_us_; }
  double delay_mean_us() const { return delay_mean_us_; }
  /// The model as it stands now (the send window follows it at the next refresh).
  ArrivalModel model() const;
  /// Probability that a packet after an arrived one starts a loss burst: the largest of the long
  /// memory estimate, the fast estimate beyond its noise, and the pessimistic prior (which halves
  /// every prior_half_life_slots resolved slots).
  double burst_start_probability() const;
  /// Mean loss burst length, with the prior counted as prior_burst_count bursts of prior_burst_length.
  double mean_burst_length() const;
  /// The longest run of lost packets that counts as a loss burst: max_seq_gap packets or outage_us,
  /// whichever is longer (max_seq_gap until the period is known). A longer run is an outage, a link
  /// failure the robot should stop for, and is left out of the loss model.
  uint64_t longest_burst_slots() const;
  /// The per-slot decay of the long-memory loss counts: config loss_gain until warm, then the smaller
  /// of it and period / loss_memory_us (never under 2^-20), so that the memory lasts at least
  /// loss_memory_us at any send rate.
  double loss_gain() const;
  /// Slots resolved since construction (the prior's clock).
  double resolved_slots() const { return resolved_slots_; }

 private:
  void sample_period(double sample_us);
  void sample_delay(double sample_us);
  void refresh();

  AdaptiveConfig config_;
  SourceWindowConfig bounds_;
  bool has_previous_ = false;
  int64_t previous_sent_us_ = 0;
  uint32_t period_samples_ = 0;
  uint32_t outliers_in_row_ = 0;
  double period_us_ = 0.0;
  double period_variance_us2_ = 0.0;
  double delay_samples_ = 0.0;
  double delay_mean_us_ = 0.0;
  double delay_upper_variance_us2_ = 0.0;
  // Decayed counts of resolved slots: slots, loss bursts, slots lost in them (long and fast memory).
  double slots_ = 0.0, bursts_ = 0.0, burst_losses_ = 0.0;
  double fast_slots_ = 0.0, fast_bursts_ = 0.0, fast_burst_losses_ = 0.0;
  double resolved_slots_ = 0.0;
  bool burst_seen_ = false;
  uint32_t packets_since_refresh_ = 0;
  bool refreshed_ = false;
  int64_t send_window_us_;
};

}  // namespace fogbot::edge
