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

/// Bounds of one source's adaptive window. The window never leaves [floor_us, ceiling_us]; before the
/// estimator has warmed up initial_us applies.
struct SourceWindowConfig {
  int64_t initial_us = 250000;
  int64_t floor_us = 20000;
  int64_t ceiling_us = 250000;
  /// Throws unless 0 < floor_us <= initial_us <= ceiling_us.
  void validate(const char* source) const;
};

/// The adaptive liveness estimator: "expected arrival + safety margin" (Chen et al.) with TCP's RTO
/// estimators, plus a loss-burst model learnt from sequence gaps:
///   window = (1 + L + guard_periods) * period + margin_k * (period_dev + delay_dev)
/// where L, the number of consecutive lost packets tolerated, is the smallest value (within
/// [min_tolerated_losses, max_tolerated_losses]) for which the expected rate of false stops,
/// (burst starts per second) * P(burst longer than L), stays under false_stop_budget_per_s. Burst
/// lengths are taken as geometric with the measured mean. The window is then clamped to
/// [min_periods * period, max_periods * period] and to the source's [floor_us, ceiling_us].
struct AdaptiveConfig {
  double min_tolerated_losses = 1.0;   ///< a single lost packet never stops the robot
  double max_tolerated_losses = 12.0;
  double guard_periods = 0.5;          ///< slack so a packet due exactly at the deadline is not late
  double false_stop_budget_per_s = 1e-3;  ///< modelled false stops per held second: the 0.1 % goal
  double margin_k = 4.0;          ///< deviations of margin (TCP RTO uses 4)
  double min_periods = 2.0;       ///< the window is never under this many periods
  double max_periods = 20.0;      ///< nor over this many
  double period_gain = 0.125;     ///< EWMA gain of the means (TCP's alpha, 1/8)
  double deviation_gain = 1.0 / 16.0;  ///< EWMA gain of the mean deviations (TCP uses 1/4; a
                                       ///< liveness window wants a steadier spread: ~16 samples)
  double loss_gain = 1.0 / 512.0; ///< per packet slot, fast EWMA gain of the burst-start probability
  double loss_gain_slow = 1.0 / 8192.0;  ///< and the slow one's (no prior: it remembers rare bursts)
  double burst_gain = 1.0 / 16.0; ///< per burst, EWMA gain of the mean burst length
  double prior_burst_start = 0.01;   ///< pessimistic prior: 1 % of packets start a loss burst ...
  double prior_burst_length = 2.0;   ///< ... of mean length 2
  uint32_t warmup_samples = 4;    ///< period samples before the estimate replaces initial_us
  double outlier_factor = 4.0;    ///< a period sample over this many periods is an outlier ...
  uint32_t outlier_reset = 3;     ///< ... and this many in a row re-seed the estimate (slower source)
  uint64_t max_seq_gap = 16;      ///< inter-arrivals across a larger sequence gap are not sampled
  /// Per source, indexed by Source: teleop (50 Hz console) and pickup (3 to 5 Hz IBVS controller).
  std::array<SourceWindowConfig, kSourceCount> windows{
      SourceWindowConfig{250000, 20000, 250000}, SourceWindowConfig{1000000, 100000, 1500000}};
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
