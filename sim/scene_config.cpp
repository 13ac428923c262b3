#include "sim/scene_config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "sim/value_range.hpp"

namespace fogbot::sim {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("SceneConfig: " + message);
}

}  // namespace

void SceneConfig::validate() const {
  require(std::isfinite(robot_start.x_m) && std::isfinite(robot_start.y_m) &&
              std::isfinite(robot_start.yaw_rad),
          "robot_start must be finite");
  const RobotModel& m = controller.model;
  require(in_range(start_height_m, m.min_height_m(), m.max_height_m()),
          "start_height_m must lie in the knee range's heights");
  require(box_position_m.allFinite() && std::isfinite(box_yaw_rad), "box pose must be finite");
  require(in_range(box_height_m, box_size_m / 2.0 + 0.05, 1.5), "box_height_m must be in (size/2+0.05, 1.5]");
  require(in_range(box_mass_kg, 0.05, 10.0), "box_mass_kg must be in [0.05, 10]");
  require(in_range(box_size_m, 0.1, 0.6), "box_size_m must be in [0.1, 0.6]");
  require(tag_id >= 0 && tag_id <= 586, "tag_id must be in [0, 586] (tag36h11)");
  require(in_range(tag_size_m, 0.01, box_size_m * 0.8), "tag_size_m must fit on the box face");
  if (box == BoxPlacement::carrier) carrier.validate();
  if (second_box) {
    require(second_box->position_m.allFinite() && std::isfinite(second_box->yaw_rad), "second_box pose must be finite");
    require(second_box->tag_id >= 0 && second_box->tag_id <= 586 && second_box->tag_id != tag_id,
            "second_box.tag_id must be in [0, 586] (tag36h11) and differ from tag_id");
    // A table's diagonal is 1 m (0.8 x 0.6): boxes at least that far apart keep their tables apart.
    require(box == BoxPlacement::none || (second_box->position_m - box_position_m).norm() >= 1.0,
            "second_box must stand at least 1 m from the box (their tables would overlap)");
  }
  require(in_range(slope_rad, -fault_limits::kMaxSlopeRad, fault_limits::kMaxSlopeRad),
          "slope_rad must be in [-0.35, 0.35]");
  require(in_range(floor_friction, fault_limits::kMinFloorFriction, fault_limits::kMaxFloorFriction),
          "floor_friction must be in [0.05, 5]");
  require(in_range(imu.accel_noise_mps2, 0.0, 5.0) && in_range(imu.gyro_noise_radps, 0.0, 1.0),
          "IMU noise out of range");
  require(imu.accel_bias_mps2.allFinite() && imu.accel_bias_mps2.norm() <= 5.0 &&
              imu.gyro_bias_radps.allFinite() && imu.gyro_bias_radps.norm() <= 1.0,
          "IMU bias out of range");
  if (pushes.enabled) {
    require(in_range(pushes.impulse_ns, 0.0, 100.0), "pushes.impulse_ns must be in [0, 100]");
    require(in_range(pushes.min_interval_s, 0.1, 3600.0) &&
                in_range(pushes.max_interval_s, pushes.min_interval_s, 3600.0),
            "push intervals must satisfy 0.1 <= min <= max");
  }
  require(in_range(camera_rate_hz, 0.1, 120.0), "camera_rate_hz must be in [0.1, 120]");
  require(solver_iterations >= 5 && solver_iterations <= 200, "solver_iterations must be in [5, 200]");
  controller.validate();
}

}  // namespace fogbot::sim
