#include "sim/carrier.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "sim/value_range.hpp"

namespace fogbot::sim {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("CarrierConfig: " + message);
}

}  // namespace

void CarrierConfig::validate() const {
  require(waypoint_count >= 1 && waypoint_count <= kMaxWaypoints, "waypoint_count must be in [1, 32]");
  for (size_t i = 0; i < waypoint_count; ++i) {
    require(waypoints[i].allFinite(), "waypoints must be finite");
  }
  require(in_range(speed_mps, 0.05, 2.0), "speed_mps must be in [0.05, 2]");
  require(in_range(dwell_s, 0.0, 60.0), "dwell_s must be in [0, 60]");
  require(in_range(hold_height_m, 0.2, 1.5) && hold_height_m > 0.2, "hold_height_m must be in (0.2, 1.5]");
  if (random_path) {
    require(random_waypoints >= 1 && random_waypoints < kMaxWaypoints,
            "random_waypoints must be in [1, 31]");
    require(std::isfinite(x_min_m) && std::isfinite(x_max_m) && x_min_m <= x_max_m,
            "x_min_m must be <= x_max_m");
    require(std::isfinite(y_min_m) && std::isfinite(y_max_m) && y_min_m <= y_max_m,
            "y_min_m must be <= y_max_m");
    require(in_range(speed_min_mps, 0.05, 2.0) && in_range(speed_max_mps, 0.05, 2.0) &&
                speed_min_mps <= speed_max_mps,
            "random speeds must satisfy 0.05 <= min <= max <= 2");
  }
  require(in_range(dodge_delay_s, 0.0, 10.0), "dodge_delay_s must be in [0, 10]");
  require(dodge_offset_m.allFinite() && dodge_offset_m.norm() <= 5.0, "dodge_offset_m must be <= 5 m");
  require(in_range(release_after_attach_s, 0.0, 10.0), "release_after_attach_s must be in [0, 10]");
  require(in_range(face_robot_radps, 0.0, 6.0), "face_robot_radps must be in [0, 6]");
  require(in_range(keep_clear_m, 0.0, 2.0), "keep_clear_m must be in [0, 2]");
}

Carrier::Carrier(const CarrierConfig& config, uint64_t seed) : config_(config) {
  config_.validate();
  points_[0] = config_.waypoints[0];
  leg_speed_mps_.fill(config_.speed_mps);
  if (config_.random_path) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> x(config_.x_min_m, config_.x_max_m);
    std::uniform_real_distribution<double> y(config_.y_min_m, config_.y_max_m);
    std::uniform_real_distribution<double> speed(config_.speed_min_mps, config_.speed_max_mps);
    count_ = 1 + config_.random_waypoints;
    for (size_t i = 1; i < count_; ++i) {
      const double px = x(rng);
      const double py = y(rng);
      points_[i] = {px, py};
      leg_speed_mps_[i] = speed(rng);
    }
  } else {
    count_ = config_.waypoint_count;
    for (size_t i = 1; i < count_; ++i) points_[i] = config_.waypoints[i];
  }
}

Eigen::Vector3d Carrier::box_position(int64_t now_us) const {
  double t = static_cast<double>(std::max<int64_t>(now_us, 0)) * 1e-6;
  Eigen::Vector2d position = points_[0];
  // Dwell at each waypoint, then walk the leg to the next one at its speed.
  for (size_t i = 1; i < count_; ++i) {
    if (t <= config_.dwell_s) break;
    t -= config_.dwell_s;
    const Eigen::Vector2d leg = points_[i] - points_[i - 1];
    const double duration = leg.norm() / leg_speed_mps_[i];
    if (t < duration) {
      position = points_[i - 1] + leg * (t / duration);
      t = -1.0;
      break;
    }
    t -= duration;
    position = points_[i];
  }
  if (dodge_start_us_ >= 0) {
    const double since = static_cast<double>(now_us - dodge_start_us_) * 1e-6 - config_.dodge_delay_s;
    const double length = config_.dodge_offset_m.norm();
    if (since > 0.0 && length > 0.0) {
      const double fraction = std::min(1.0, since * config_.speed_mps / length);
      position += fraction * config_.dodge_offset_m;
    }
  }
  return {position.x(), position.y(), config_.hold_height_m};
}

void Carrier::on_grasp_committed(int64_t now_us) {
  if (config_.dodge_on_grasp && dodge_start_us_ < 0) dodge_start_us_ = now_us;
}

}  // namespace fogbot::sim
