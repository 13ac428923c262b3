// What defines a simulated scene: the robot's start, the box and where it starts (table, carrier,
// floor), the faults, the camera and the controller. Validated once by World's constructor; the
// defaults are the pickup scene of scene_geometry.hpp.
#pragma once

#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "sim/balance_law.hpp"
#include "sim/camera/renderer.hpp"
#include "sim/carrier.hpp"
#include "sim/scene_geometry.hpp"

namespace fogbot::sim {

/// A planar pose on the floor.
struct Pose2 {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

/// Where the box starts.
enum class BoxPlacement : uint8_t {
  table,    ///< on the table (the default static scene)
  carrier,  ///< held by the kinematic carrier
  floor,    ///< on the floor at box_position_m (x, y)
  none,     ///< no box, no table
};

/// A second tagged box, on a table of its own at the first box's height, fixed in place: no body, so it
/// cannot be lifted or pushed (the grasp aid holds the first box only), but the camera sees it and the
/// robot's chassis and hands bump into it and its table. The scene of a pickup among several tags.
struct FixedBoxConfig {
  Eigen::Vector2d position_m{2.0, 1.0};  ///< box centre (x, y)
  double yaw_rad = 0.0;                  ///< 0: the tag face looks along -x
  int tag_id = 1;                        ///< tag36h11 id, [0, 586], not the first box's
};

/// IMU imperfections (accelerometer and gyro in the chassis frame).
struct ImuConfig {
  double accel_noise_mps2 = 0.05;  ///< white noise standard deviation per sample
  double gyro_noise_radps = 0.002;
  Eigen::Vector3d accel_bias_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d gyro_bias_radps = Eigen::Vector3d::Zero();
};

/// Seeded random pushes on the chassis: horizontal, random direction, every
/// [min_interval_s, max_interval_s] (uniform), each an impulse of impulse_ns over 10 ms.
struct RandomPushConfig {
  bool enabled = false;
  double impulse_ns = 5.0;
  double min_interval_s = 3.0;
  double max_interval_s = 6.0;
};

/// Everything that defines a scene. Validated by World's constructor.
struct SceneConfig {
  uint64_t seed = 1;
  Pose2 robot_start{};
  double start_height_m = scene::kGraspHeightM;  ///< hip-to-axle, middle of the knee range
  BoxPlacement box = BoxPlacement::table;
  Eigen::Vector2d box_position_m{scene::kBoxStartXM, 0.0};  ///< box centre (x, y); table follows it
  double box_yaw_rad = 0.0;  ///< 0: the tag face looks along -x (at the robot)
  double box_height_m = scene::kBoxCentreHeightM;  ///< box centre height on the table
  double box_mass_kg = scene::kBoxMassKg;
  double box_size_m = scene::kBoxSizeM;
  int tag_id = scene::kTagId;
  double tag_size_m = scene::kTagSizeM;
  CarrierConfig carrier{};  ///< used when box == carrier
  std::optional<FixedBoxConfig> second_box;  ///< none by default; same size and tag size as the box
  // Faults.
  double slope_rad = 0.0;       ///< gravity tilt about world y: the floor rises towards +x
  double floor_friction = 1.0;  ///< Coulomb mu of wheel and box contacts with the floor
  ImuConfig imu{};
  RandomPushConfig pushes{};
  // Camera.
  bool camera = true;
  double camera_rate_hz = scene::kCameraRateHz;
  CameraConfig camera_config{};
  // Control and physics.
  BalanceConfig controller{};
  bool internal_controller = true;  ///< false: set_actuators() drives the robot (external control)
  int solver_iterations = 6;        ///< dWorldQuickStep iterations (8: accuracy vs speed, docs/sim.md)

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// Ranges of the faults, which SceneConfig::validate() and World's run-time fault setters keep to.
namespace fault_limits {
inline constexpr double kMaxSlopeRad = 0.35;  ///< |slope_rad|
inline constexpr double kMinFloorFriction = 0.05;
inline constexpr double kMaxFloorFriction = 5.0;
inline constexpr double kMaxAddedBoxMassKg = 10.0;  ///< per World::add_box_mass call
}  // namespace fault_limits

}  // namespace fogbot::sim
