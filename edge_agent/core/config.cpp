#include "edge_agent/core/config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace fogbot::edge {
namespace {

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("EdgeConfig: " + message);
}

bool positive(double value) { return std::isfinite(value) && value > 0.0; }

}  // namespace

void RampLimits::validate(const char* axis) const {
  const std::string name(axis);
  require(positive(accel), name + ".accel must be finite and > 0");
  require(positive(decel), name + ".decel must be finite and > 0");
  require(positive(jerk), name + ".jerk must be finite and > 0");
  require(positive(decel_jerk), name + ".decel_jerk must be finite and > 0");
  require(decel >= accel, name + ".decel must be >= accel (stops are sharper than starts)");
  require(decel_jerk >= jerk, name + ".decel_jerk must be >= jerk (stops are sharper than starts)");
}

void AxisConfig::validate(const char* axis) const {
  normal.validate(axis);
  const std::string name(axis);
  require(positive(estop_decel) && estop_decel >= normal.decel,
          name + ".estop_decel must be finite and >= decel");
  require(positive(estop_jerk) && estop_jerk >= normal.decel_jerk,
          name + ".estop_jerk must be finite and >= decel_jerk");
  require(positive(max_abs), name + ".max_abs must be finite and > 0");
}

void SourceWindowConfig::validate(const char* source) const {
  const std::string name = std::string("adaptive.windows[") + source + "]";
  require(floor_us > 0, name + ".floor_us must be > 0");
  require(floor_us <= initial_us, name + ".floor_us must be <= initial_us");
  require(initial_us <= ceiling_us, name + ".initial_us must be <= ceiling_us");
}

void AdaptiveConfig::validate() const {
  auto in_unit = [](double value) { return std::isfinite(value) && value > 0.0 && value <= 1.0; };
  require(std::isfinite(false_stop_budget_per_s) && false_stop_budget_per_s > 0.0,
          "adaptive.false_stop_budget_per_s must be finite and > 0");
  require(in_unit(model_budget_fraction), "adaptive.model_budget_fraction must be in (0, 1]");
  require(std::isfinite(min_tolerated_losses) && min_tolerated_losses >= 0.0 && min_tolerated_losses <= 100.0,
          "adaptive.min_tolerated_losses must be in [0, 100]");
  require(in_unit(period_gain), "adaptive.period_gain must be in (0, 1]");
  require(in_unit(deviation_gain), "adaptive.deviation_gain must be in (0, 1]");
  require(in_unit(delay_gain), "adaptive.delay_gain must be in (0, 1]");
  require(std::isfinite(min_spread_us) && min_spread_us >= 0.0, "adaptive.min_spread_us must be finite and >= 0");
  require(std::isfinite(spread_confidence_z) && spread_confidence_z >= 0.0 && spread_confidence_z <= 10.0,
          "adaptive.spread_confidence_z must be in [0, 10]");
  require(in_unit(loss_gain), "adaptive.loss_gain must be in (0, 1]");
  require(std::isfinite(loss_memory_us) && loss_memory_us >= 0.0 && loss_memory_us <= 1e11,
          "adaptive.loss_memory_us must be in [0, 1e5 s]");
  require(in_unit(loss_gain_fast) && loss_gain_fast >= loss_gain,
          "adaptive.loss_gain_fast must be in [loss_gain, 1]");
  require(std::isfinite(fast_confidence_z) && fast_confidence_z >= 0.0 && fast_confidence_z <= 10.0,
          "adaptive.fast_confidence_z must be in [0, 10]");
  require(std::isfinite(prior_burst_start) && prior_burst_start >= 0.0 && prior_burst_start <= 1.0,
          "adaptive.prior_burst_start must be in [0, 1]");
  require(std::isfinite(prior_burst_length) && prior_burst_length >= 1.0,
          "adaptive.prior_burst_length must be >= 1");
  require(std::isfinite(prior_burst_count) && prior_burst_count > 0.0,
          "adaptive.prior_burst_count must be finite and > 0");
  require(std::isfinite(prior_half_life_slots) && prior_half_life_slots > 0.0,
          "adaptive.prior_half_life_slots must be finite and > 0");
  require(warmup_samples >= 1, "adaptive.warmup_samples must be >= 1");
  require(refresh_packets >= 1, "adaptive.refresh_packets must be >= 1");
  require(std::isfinite(outlier_factor) && outlier_factor > 1.0,
          "adaptive.outlier_factor must be > 1");
  require(outlier_reset >= 1, "adaptive.outlier_reset must be >= 1");
  require(max_seq_gap >= 1, "adaptive.max_seq_gap must be >= 1");
  require(outage_us > 0, "adaptive.outage_us must be > 0");
  windows[0].validate(to_string(Source::teleop));
  windows[1].validate(to_string(Source::pickup));
}

void HeightConfig::validate() const {
  require(std::isfinite(min_m) && std::isfinite(max_m) && std::isfinite(start_m),
          "height limits must be finite");
  require(min_m < max_m, "height.min_m must be < height.max_m");
  require(start_m >= min_m && start_m <= max_m, "height.start_m must lie within [min_m, max_m]");
}

void EdgeConfig::validate() const {
  require(mode == LivenessMode::fixed || mode == LivenessMode::adaptive, "mode is not a known value");
  require(tick_us > 0 && tick_us <= 100000, "tick_us must be in (0, 100000]");
  require(fixed_window_us > tick_us, "fixed_window_us must be longer than one tick");
  require(max_future_us >= 0 && max_future_us <= 1000000, "max_future_us must be in [0, 1 s]");
  require(std::isfinite(input_epsilon) && input_epsilon >= 0.0 && input_epsilon < 0.1,
          "input_epsilon must be in [0, 0.1)");
  adaptive.validate();
  for (const auto& window : adaptive.windows) {
    require(window.floor_us > tick_us, "adaptive window floors must be longer than one tick");
  }
  linear.validate("linear");
  yaw.validate("yaw");
  height_rate.validate("height_rate");
  height.validate();
}

}  // namespace fogbot::edge
