#include "edge_agent/core/jerk_limited_ramp.hpp"

#include <algorithm>
#include <cmath>

namespace fogbot::edge {
namespace {

// Below this distance, with the acceleration small enough to be dropped in one tick, the value lands.
constexpr double kLandingDistance = 1e-5;

double sign(double x) { return x > 0.0 ? 1.0 : (x < 0.0 ? -1.0 : 0.0); }

}  // namespace

double JerkLimitedRamp::step(double target, double dt_s, const RampLimits& limits) {
  if (!(dt_s > 0.0)) return value_;
  const double error = target - value_;
  // Decelerating: the value moves towards zero (its magnitude shrinks) on its way to the target.
  const bool decelerating = value_ != 0.0 && error * value_ < 0.0;
  const double max_rate = decelerating ? limits.decel : limits.accel;
  const double max_jerk = decelerating ? limits.decel_jerk : limits.jerk;
  const double jerk_step = max_jerk * dt_s;
  if (std::abs(error) <= kLandingDistance && std::abs(rate_) <= jerk_step) {
    value_ = target;
    rate_ = 0.0;
    return value_;
  }
  if (rate_ * error < 0.0) rate_ = 0.0;  // see the header: never keep pushing away from the target
  // The largest rate r that still lets the value come to rest on the target when the rate is then
  // unwound by jerk_step per tick. In discrete time, after this tick the remaining distance is
  // |e| - r dt and unwinding covers r^2 / (2 j) - r dt / 2, so r^2 / (2 j) + r dt / 2 <= |e|.
  const double distance = std::abs(error);
  const double braking_rate =
      max_jerk * (-0.5 * dt_s + std::sqrt(0.25 * dt_s * dt_s + 2.0 * distance / max_jerk));
  const double wanted = sign(error) * std::min(max_rate, braking_rate);
  rate_ += std::clamp(wanted - rate_, -jerk_step, jerk_step);
  const double next = value_ + rate_ * dt_s;
  if ((target - next) * error <= 0.0) {  // reached or crossed the target: land on it
    value_ = target;
    rate_ = 0.0;
  } else {
    value_ = next;
  }
  return value_;
}

RampLimits estop_limits(const AxisConfig& axis) {
  RampLimits limits = axis.normal;
  limits.decel = axis.estop_decel;
  limits.decel_jerk = axis.estop_jerk;
  return limits;
}

}  // namespace fogbot::edge
