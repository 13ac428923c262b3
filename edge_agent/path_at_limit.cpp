#include "edge_agent/path_at_limit.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace fogbot::edge {

void SpeedLimits::validate() const {
  if (!std::isfinite(linear_mps) || linear_mps <= 0) throw std::invalid_argument("linear_mps must be finite and > 0");
  if (!std::isfinite(yaw_radps) || yaw_radps <= 0) throw std::invalid_argument("yaw_radps must be finite and > 0");
}

PathAtLimit::PathAtLimit(const SpeedLimits& limits, std::int64_t sample_period_us)
    : limits_(limits), sample_period_us_(sample_period_us) {
  limits_.validate();
  if (sample_period_us_ <= 0) throw std::invalid_argument("sample_period_us must be > 0");
}

void PathAtLimit::on_pose(std::int64_t now_us, double x_m, double y_m, double yaw_rad) {
  if (closed_ || !std::isfinite(x_m) || !std::isfinite(y_m) || !std::isfinite(yaw_rad)) return;
  if (!last_) {
    last_ = Pose{now_us, x_m, y_m, yaw_rad};
    return;
  }
  if (now_us - last_->t_us < sample_period_us_) return;
  const double ds = std::hypot(x_m - last_->x_m, y_m - last_->y_m);
  const double dyaw = std::abs(std::remainder(yaw_rad - last_->yaw_rad, 2.0 * M_PI));
  length_m_ += ds;
  rotation_rad_ += dyaw;
  at_limit_s_ += std::max(ds / limits_.linear_mps, dyaw / limits_.yaw_radps);
  last_ = Pose{now_us, x_m, y_m, yaw_rad};
}

}  // namespace fogbot::edge
