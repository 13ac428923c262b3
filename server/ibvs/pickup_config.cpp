#include "server/ibvs/pickup_config.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fogbot::server::ibvs {
namespace {

void require(bool ok, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("PickupConfig: ") + what);
}

bool positive_finite(double value) { return value > 0 && std::isfinite(value); }

}  // namespace

void validate(const PickupConfig& c, const CameraModel& camera) {
  validate(camera);
  require(positive_finite(c.tag_size_m), "tag_size_m must be finite and > 0");
  require(positive_finite(c.target_size_px), "target_size_px must be finite and > 0");
  require(c.target_size_px < std::min(camera.width_px, camera.height_px),
          "target_size_px must fit in the image");
  require(c.target_x_px >= 0 && c.target_x_px < camera.width_px,
          "target_x_px must lie in the image");
  require(c.target_y_px >= 0 && c.target_y_px < camera.height_px,
          "target_y_px must lie in the image");
  require(positive_finite(c.tolerance_x_px) && positive_finite(c.tolerance_y_px) &&
              positive_finite(c.tolerance_size_px),
          "tolerances must be finite and > 0");
  require(c.tolerance_size_px < c.target_size_px, "tolerance_size_px must be < target_size_px");
  require(positive_finite(c.lambda_per_s), "lambda_per_s must be finite and > 0");
  require(positive_finite(c.rate_hz) && c.rate_hz <= 100, "rate_hz must be in (0, 100]");
  require(c.lambda_per_s / c.rate_hz < 2.0,
          "lambda_per_s / rate_hz must be < 2 (unstable even without delay)");
  require(c.coast_us >= 0, "coast_us must be >= 0");
  require(c.frame_timeout_us > 0, "frame_timeout_us must be > 0");
  require(positive_finite(c.search_yaw_rate_radps), "search_yaw_rate_radps must be finite and > 0");
  require(c.search_timeout_us >= 0, "search_timeout_us must be >= 0");
  require(positive_finite(c.search_sweep_rad) && c.search_sweep_rad <= 3.2, "search_sweep_rad must be in (0, 3.2]");
  require(c.occlusion_wait_us >= 0, "occlusion_wait_us must be >= 0");
  require(c.search_too_close_factor > 0 && std::isfinite(c.search_too_close_factor),
          "search_too_close_factor must be finite and > 0");
  require(c.search_reverse_m >= 0 && std::isfinite(c.search_reverse_m), "search_reverse_m must be >= 0");
  require(positive_finite(c.search_reverse_speed_mps), "search_reverse_speed_mps must be finite and > 0");
  require(positive_finite(c.search_near_field_m), "search_near_field_m must be finite and > 0");
  require(positive_finite(c.search_return_standoff_m) && c.search_return_standoff_m >= c.search_near_field_m,
          "search_return_standoff_m must be finite and >= search_near_field_m");
  require(positive_finite(c.search_return_speed_mps), "search_return_speed_mps must be finite and > 0");
  require(positive_finite(c.search_return_max_m), "search_return_max_m must be finite and > 0");
  require(c.search_return_timeout_us >= 0, "search_return_timeout_us must be >= 0");
  require(positive_finite(c.max_linear_mps) && positive_finite(c.max_yaw_rate_radps) &&
              positive_finite(c.max_height_rate_mps),
          "speed limits must be finite and > 0");
  require(c.dwell_steps >= 1, "dwell_steps must be >= 1");
  require(c.commit_fraction > 0 && c.commit_fraction <= 1, "commit_fraction must be in (0, 1]");
  require(c.max_retries >= 0 && c.max_retries <= 100, "max_retries must be in [0, 100]");
  require(c.target_tag_id >= -1, "target_tag_id must be >= -1");
  require(positive_finite(c.max_target_speed_mps), "max_target_speed_mps must be finite and > 0");
  require(c.edge_margin_px >= 0 && std::isfinite(c.edge_margin_px), "edge_margin_px must be >= 0");
  require(c.fallback_factor >= 1 && std::isfinite(c.fallback_factor), "fallback_factor must be >= 1");
  require(c.normal_steer_gain >= 0 && std::isfinite(c.normal_steer_gain), "normal_steer_gain must be >= 0");
  require(c.normal_steer_max >= 0 && c.normal_steer_max <= 0.5, "normal_steer_max must be in [0, 0.5]");
  require(c.normal_steer_fade_from > 0 && c.normal_steer_fade_from < c.normal_steer_fade_to &&
              c.normal_steer_fade_to <= 1,
          "normal_steer_fade_from and _to must satisfy 0 < from < to <= 1");
  require(c.normal_steer_max_target_mps >= 0 && std::isfinite(c.normal_steer_max_target_mps),
          "normal_steer_max_target_mps must be >= 0");
  require(c.normal_min_edge_difference >= 0 && c.normal_min_edge_difference < 1,
          "normal_min_edge_difference must be in [0, 1)");
  require(c.box_moved_factor >= 1 && std::isfinite(c.box_moved_factor),
          "box_moved_factor must be >= 1");
  require(c.box_moved_frames >= 1, "box_moved_frames must be >= 1");
  require(positive_finite(c.backoff_distance_m), "backoff_distance_m must be finite and > 0");
  require(positive_finite(c.backoff_speed_mps) && c.backoff_speed_mps <= c.max_linear_mps,
          "backoff_speed_mps must be in (0, max_linear_mps]");
  require(c.grasp_timeout_us > 0, "grasp_timeout_us must be > 0");
  require(c.pickup_timeout_us > 0, "pickup_timeout_us must be > 0");
  require(c.default_round_trip_us >= 0, "default_round_trip_us must be >= 0");
  require(c.robot_response_us >= 0, "robot_response_us must be >= 0");
  require(positive_finite(c.pixel_noise_px), "pixel_noise_px must be finite and > 0");
  require(positive_finite(c.target_accel_noise_mps2), "target_accel_noise_mps2 must be finite and > 0");
  require(positive_finite(c.max_target_speed_estimate_mps),
          "max_target_speed_estimate_mps must be finite and > 0");
}

bool within_tolerance(const PickupConfig& config, double error_x_px, double error_y_px,
                      double error_size_px, double factor) {
  return std::abs(error_x_px) <= factor * config.tolerance_x_px &&
         std::abs(error_y_px) <= factor * config.tolerance_y_px &&
         std::abs(error_size_px) <= factor * config.tolerance_size_px;
}

}  // namespace fogbot::server::ibvs
