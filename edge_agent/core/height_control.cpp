#include "edge_agent/core/height_control.hpp"

#include <algorithm>
#include <cmath>

namespace fogbot::edge {

HeightControl::HeightControl(const HeightConfig& height, const AxisConfig& rate_axis)
    : height_(height), axis_(rate_axis), height_m_(height.start_m) {
  height_.validate();
  axis_.validate("height_rate");
}

void HeightControl::step(double rate_mps, std::optional<double> target_m, double dt_s, bool estop) {
  if (!(dt_s > 0.0)) return;
  const RampLimits limits = estop ? estop_limits(axis_) : axis_.normal;
  double wanted = std::clamp(rate_mps, -axis_.max_abs, axis_.max_abs);
  double upper = height_.max_m;
  double lower = height_.min_m;
  if (target_m.has_value()) {
    const double target = std::clamp(*target_m, height_.min_m, height_.max_m);
    wanted = target > height_m_ ? axis_.max_abs : (target < height_m_ ? -axis_.max_abs : 0.0);
    upper = std::max(target, height_m_);
    lower = std::min(target, height_m_);
  }
  // Brake onto the limit (or the absolute target): the rate that can still stop within the distance.
  const double brake = limits.decel * 0.5;  // margin for the jerk-limited build-up of deceleration
  wanted = std::min(wanted, std::sqrt(2.0 * brake * std::max(0.0, upper - height_m_)));
  wanted = std::max(wanted, -std::sqrt(2.0 * brake * std::max(0.0, height_m_ - lower)));
  if (estop) wanted = 0.0;
  const double rate = ramp_.step(wanted, dt_s, limits);
  height_m_ += rate * dt_s;
  if (height_m_ >= height_.max_m && rate > 0.0) {
    height_m_ = height_.max_m;
    ramp_.reset(0.0);  // resting on the limit: no further push
  } else if (height_m_ <= height_.min_m && rate < 0.0) {
    height_m_ = height_.min_m;
    ramp_.reset(0.0);
  }
  height_m_ = std::clamp(height_m_, height_.min_m, height_.max_m);
}

}  // namespace fogbot::edge
