#pragma once
// Body height through the knees. Commands carry a height rate (m/s) or an absolute target; the rate
// is shaped by a jerk-limited ramp and integrated into a height clamped to [min_m, max_m]. Near a
// limit the allowed rate shrinks as sqrt(2 * decel * distance), so the knees brake onto the limit
// instead of hitting it.

#include <optional>

#include "edge_agent/core/config.hpp"
#include "edge_agent/core/jerk_limited_ramp.hpp"

namespace fogbot::edge {

class HeightControl {
 public:
  /// Validates both configurations (throws std::invalid_argument).
  HeightControl(const HeightConfig& height, const AxisConfig& rate_axis);

  /// Advances by dt_s. rate_mps is the wanted height rate (saturated to max_abs); when target_m is set
  /// it is used instead (clamped to the limits). estop selects the e-stop deceleration.
  void step(double rate_mps, std::optional<double> target_m, double dt_s, bool estop);

  double height_m() const { return height_m_; }
  double rate_mps() const { return ramp_.value(); }

 private:
  HeightConfig height_;
  AxisConfig axis_;
  double height_m_;
  JerkLimitedRamp ramp_;
};

}  // namespace fogbot::edge
