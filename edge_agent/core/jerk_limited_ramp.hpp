#pragma once
// A jerk-limited, asymmetric rate limiter for one axis (after control_toolbox::RateLimiter, with a
// second-order stage). The value follows its target with bounded acceleration and bounded jerk, and
// never overshoots it. Deceleration (magnitude shrinking) has its own, sharper, limits.
//
// One deliberate exception to the jerk limit: when the target turns against the current acceleration
// (e.g. a stop while accelerating), that acceleration is removed at once rather than unwound at the
// jerk limit, so a stop never lets the velocity grow further and every ramp-down is monotone.

#include "edge_agent/core/config.hpp"

namespace fogbot::edge {

class JerkLimitedRamp {
 public:
  explicit JerkLimitedRamp(double initial_value = 0.0) : value_(initial_value) {}

  /// Advances by dt_s towards target under the given limits (validated by the caller's config) and
  /// returns the new value. dt_s <= 0 leaves the state unchanged.
  double step(double target, double dt_s, const RampLimits& limits);

  double value() const { return value_; }
  double rate() const { return rate_; }
  /// True when the value is at rest on its target (no acceleration left).
  bool settled(double target) const { return value_ == target && rate_ == 0.0; }
  void reset(double value) { value_ = value; rate_ = 0.0; }

 private:
  double value_ = 0.0;
  double rate_ = 0.0;  // the value's derivative (acceleration for a velocity axis)
};

/// Limits for an e-stop ramp on an axis: the e-stop deceleration and jerk for slowing down.
RampLimits estop_limits(const AxisConfig& axis);

}  // namespace fogbot::edge
