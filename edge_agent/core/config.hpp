#pragma once
// Configuration of the command core. Every struct has a validate() that throws std::invalid_argument
// with a message naming the field; the units' constructors call it, so a bad configuration fails
// loudly at start-up. Defaults and their sources are documented in docs/edge_core.md.

#include <array>
#include <cstdint>

#include "edge_agent/core/types.hpp"

namespace fogbot::edge {

/// Rate limits of one axis (units: the axis unit per s^2 and per s^3). Deceleration means "moving
/// the value towards the target while the magnitude shrinks" (ros2 diff_drive_controller's meaning).
struct RampLimits {
  double accel = 1.0;
  double decel = 2.0;
  double jerk = 5.0;         ///< how fast acceleration may build up or fall away
  double decel_jerk = 20.0;  ///< how fast deceleration may build up: sharper, so stops bite early
  /// Throws unless all are finite and > 0, decel >= accel and decel_jerk >= jerk (the paper's
  /// "sharper ramp function at the stop").
  void validate(const char* axis) const;
};

/// One axis: normal limits, the e-stop limits (maximum safe deceleration, still a ramp), and the
/// largest magnitude a command may ask for (commands beyond it are saturated, not rejected).
struct AxisConfig {
  RampLimits normal;
  double estop_decel = 4.0;
  double estop_jerk = 80.0;
  double max_abs = 1.0;
  /// Throws unless normal is valid, estop_decel >= normal.decel, estop_jerk >= normal.decel_jerk and
  /// max_abs is finite and > 0.
  void validate(const char* axis) const;
};

/// Bounds of one source's adaptive window. A deadline is never less than floor_us nor more than
/// ceiling_us after the packet's arrival, nor more than ceiling_us after its send time; before the
/// estimator has warmed up initial_us after the arrival applies.
struct SourceWindowConfig {
  int64_t initial_us = 250000;
  int64_t floor_us = 6000;
  int64_t ceiling_us = 600000;
  /// Throws unless 0 < floor_us <= initial_us <= ceiling_us.
  void validate(const char* source) const;
};

/// The adaptive liveness estimator. After an accepted packet sent at s, the source stays on until
/// s + W (kept within [floor, ceiling] of the arrival), where W, the send window, is the shortest
/// window whose modelled false-stop rate, (packets per second) * P(no later packet arrives by s + W),
/// is at most model_budget_fraction * false_stop_budget_per_s. The model (false_stop_model.hpp) is
/// the sender's period, a Gaussian arrival spread around the mean delay, and a two-state loss chain
/// (burst start and continuation probabilities) learnt from the sequence numbers. See
/// docs/edge_core.md for the choice and the numbers.
struct AdaptiveConfig {
  double false_stop_budget_per_s = 1e-3;  ///< false stops per held second: the 0.1 % goal
  double model_budget_fraction = 0.75;    ///< share of the budget the model aims at
  double min_tolerated_losses = 0.0;  ///< the send window always covers this many lost packets
  double period_gain = 0.125;          ///< EWMA gain of the period (TCP's alpha, 1/8)
  double deviation_gain = 1.0 / 16.0;  ///< EWMA gain of the period's variance
  double delay_gain = 1.0 / 256.0;     ///< EWMA gain of the delay's mean and upper spread
  double min_spread_us = 100.0;        ///< the arrival spread is never taken as less than this
  double spread_confidence_z = 1.0;    ///< spread inflation 1 + z / sqrt(delay samples in memory)
  double loss_gain = 1.0 / 65536.0;    ///< per packet slot, decay of the loss counts (long memory)
  /// The long memory of the loss counts is at least this long once the period is known: the gain is
  /// the smaller of loss_gain and period / loss_memory_us (1/65536 at 50 Hz, 1/262144 at 200 Hz), so a
  /// faster sender's bursts are counted over the same time rather than the same packets.
  double loss_memory_us = 1.31072e9;
  double loss_gain_fast = 1.0 / 512.0;  ///< and of the fast counts that catch a link turning worse
  double fast_confidence_z = 2.0;       ///< the fast estimate counts only beyond z sigma of its count
  double prior_burst_start = 0.01;      ///< pessimistic prior: 1 % of packets start a loss burst ...
  double prior_burst_length = 2.0;      ///< ... of mean length 2, which also counts as ...
  double prior_burst_count = 8.0;       ///< ... this many bursts seen, in the burst length's posterior
  double prior_half_life_slots = 40.0;  ///< the prior halves with every this many resolved slots
  uint32_t warmup_samples = 4;     ///< period samples before the estimate replaces initial_us
  uint32_t refresh_packets = 16;   ///< the send window is recomputed every this many packets
                                   ///< (every packet while the delay's memory, 1 / delay_gain, fills)
  double outlier_factor = 4.0;     ///< a period sample over this many periods is an outlier ...
  uint32_t outlier_reset = 3;      ///< ... and this many in a row re-seed the estimate (slower source)
  uint64_t max_seq_gap = 16;       ///< no period sample across a larger sequence gap
  int64_t outage_us = 250000;      ///< a loss run longer than this and than max_seq_gap packets is
                                   ///< an outage, left out of the loss model
  /// Per source, indexed by Source: teleop (50 to 200 Hz console) and pickup (3 to 5 Hz IBVS).
  std::array<SourceWindowConfig, kSourceCount> windows{
      SourceWindowConfig{250000, 6000, 600000}, SourceWindowConfig{1000000, 100000, 1500000}};
  void validate() const;
};

/// Height of the body (set through the knees), metres.
struct HeightConfig {
  double min_m = 0.30;
  double max_m = 0.60;
  double start_m = 0.45;
  /// Throws unless finite, min_m < max_m and start_m within [min_m, max_m].
  void validate() const;
};

/// Everything the command unit needs. Validated by CommandUnit's constructor.
struct EdgeConfig {
  LivenessMode mode = LivenessMode::adaptive;
  int64_t fixed_window_us = 250000;  ///< the paper's sliding window (fixed mode)
  /// Fixed mode only: the window counts from the packet's send time instead of its arrival, and
  /// never ends later than fixed_window_us after the arrival (so a clock-mapping error cannot
  /// prolong motion). This is the send-time oracle's deadline: the stop bench runs the oracle's
  /// window this way through the core as the yardstick of the adaptive mode (docs/edge_core.md).
  bool fixed_from_send_time = false;
  AdaptiveConfig adaptive;
  int64_t tick_us = 5000;            ///< 200 Hz balancer tick
  int64_t max_future_us = 50000;     ///< tolerated clock-mapping error: sent_us up to this ahead of now
  AxisConfig linear{RampLimits{1.0, 2.0, 5.0, 20.0}, 4.0, 80.0, 0.6};
  AxisConfig yaw{RampLimits{2.0, 4.0, 10.0, 40.0}, 8.0, 160.0, 1.5};
  AxisConfig height_rate{RampLimits{0.3, 0.6, 3.0, 12.0}, 1.2, 24.0, 0.10};
  HeightConfig height;
  /// Command magnitudes below this count as "no drive input" (operator override, deadzone is the
  /// console's business; this only decides whether an input is nonzero).
  double input_epsilon = 1e-3;
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

}  // namespace fogbot::edge
