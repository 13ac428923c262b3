// The simulated robot: an ODE model of an Igor-like two-wheeled, two-legged, two-armed robot on a
// ground plane with a table, a tagged box and an optional carrier, driven by the 200 Hz low-level
// controller (BalanceController) that sees only sensor readings. Physics runs at 1 kHz.
// Headless, deterministic for a seed. See docs/sim.md.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/balance_law.hpp"
#include "sim/balancer_types.hpp"
#include "sim/camera/renderer.hpp"
#include "sim/carrier.hpp"
#include "sim/robot_model.hpp"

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
  double start_height_m = 0.339278;  ///< hip-to-axle, middle of the knee range
  BoxPlacement box = BoxPlacement::table;
  Eigen::Vector2d box_position_m{2.0, 0.0};  ///< box centre (x, y); table follows it
  double box_yaw_rad = 0.0;                  ///< 0: the tag face looks along -x (at the robot)
  double box_height_m = 0.607;               ///< box centre height on the table (scene_geometry.hpp)
  double box_mass_kg = 1.0;
  double box_size_m = 0.30;
  int tag_id = 0;
  double tag_size_m = 0.16;
  CarrierConfig carrier{};                   ///< used when box == carrier
  // Faults.
  double slope_rad = 0.0;       ///< gravity tilt about world y: the floor rises towards +x
  double floor_friction = 1.0;  ///< Coulomb mu of wheel and box contacts with the floor
  ImuConfig imu{};
  RandomPushConfig pushes{};
  // Camera.
  bool camera = true;
  double camera_rate_hz = 15.0;
  CameraConfig camera_config{};
  // Control and physics.
  BalanceConfig controller{};
  bool internal_controller = true;  ///< false: set_actuators() drives the robot (external control)
  int solver_iterations = 6;        ///< dWorldQuickStep iterations (8: accuracy vs speed, docs/sim.md)

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// The simulator's true state (for tests, reports and the scene runner; never for the controller).
struct GroundTruth {
  int64_t time_us = 0;
  Eigen::Vector3d chassis_position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond chassis_orientation = Eigen::Quaterniond::Identity();
  double yaw_rad = 0.0;
  double pitch_rad = 0.0;       ///< positive nose down
  double roll_rad = 0.0;
  double tilt_rad = 0.0;        ///< angle between chassis z and world z
  double forward_speed_mps = 0.0;
  double yaw_rate_radps = 0.0;
  double true_lean_rad = 0.0;   ///< from the true CoM and axle (signed, forward positive)
  double hip_to_axle_m = 0.0;
  Eigen::Vector3d box_position_m = Eigen::Vector3d::Zero();
  Eigen::Quaterniond box_orientation = Eigen::Quaterniond::Identity();
  bool box_present = false;
  bool box_attached = false;         ///< the attachment aid (fixed joints to both hands) engaged
  bool box_on_support = false;       ///< touching the table or floor, or held by the carrier
  double box_clear_of_support_s = 0.0;  ///< continuous time clear of every support
  double box_clear_max_s = 0.0;         ///< longest such interval so far
  bool carrier_holding = false;
  Eigen::Vector3d carrier_box_target_m = Eigen::Vector3d::Zero();
  bool fallen = false;               ///< tilt > 1 rad or the chassis touched the floor
  uint64_t pushes = 0;
};

/// Counters of the world's own events.
struct WorldCounters {
  uint64_t physics_steps = 0;
  uint64_t control_ticks = 0;
  uint64_t frames_rendered = 0;
  uint64_t attachments = 0;
  uint64_t detachments = 0;
  uint64_t pushes = 0;
};

class World {
 public:
  explicit World(const SceneConfig& config);
  ~World();
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Set-points for the 200 Hz low-level controller.
  void set_command(const BalancerCommand& command);
  /// Advances physics (1 kHz) and the controller (200 Hz) by dt_us (>= 0; remainders carry over).
  void step(int64_t dt_us);

  RobotState state() const;
  GroundTruth truth() const;
  int64_t time_us() const { return time_us_; }

  /// What the sensors read now (the controller's input; noise drawn at the last control tick).
  SensorReading sensors() const;
  /// External control (internal_controller == false): actuator commands held until replaced.
  void set_actuators(const ActuatorCommand& command);

  // Fault injection.
  /// An impulse on the chassis centre, spread over 10 ms.
  void push(const Eigen::Vector3d& impulse_ns);
  void set_floor_friction(double mu);
  void set_slope(double slope_rad);
  void add_box_mass(double mass_kg);
  void set_imu_bias(const Eigen::Vector3d& accel_bias_mps2, const Eigen::Vector3d& gyro_bias_radps);

  // Camera.
  /// world_from_camera of the phone camera (OpenCV optical frame).
  Pose3 camera_pose() const;
  /// The scene as the renderer takes it.
  SceneView scene_view() const;
  /// True when a frame is due at camera_rate_hz (and the camera is enabled).
  bool camera_due() const;
  /// Renders the frame now (stamped with time_us()) and schedules the next one.
  CameraFrame render();

  const SceneConfig& config() const { return config_; }
  const WorldCounters& counters() const { return counters_; }
  const BalanceController& controller() const { return controller_; }

 private:
  struct Ode;
  void physics_step();
  void control_tick();
  void update_attachment(bool left_touch, bool right_touch);
  void schedule_next_push();

  SceneConfig config_;
  BalanceController controller_;
  std::unique_ptr<Ode> ode_;
  std::optional<Carrier> carrier_;
  std::unique_ptr<CameraRenderer> renderer_;
  BalancerCommand command_{};
  bool arm_unseen_ = false;  // command_.arm is a new action no controller tick has seen yet
  ActuatorCommand actuators_{};
  SensorReading last_reading_{};
  WorldCounters counters_{};
  int64_t time_us_ = 0;
  int64_t physics_time_us_ = 0;
  int64_t next_control_us_ = 0;
  int64_t next_frame_us_ = 0;
  int64_t next_push_us_ = -1;
  int64_t push_end_us_ = 0;
  Eigen::Vector3d push_force_n_ = Eigen::Vector3d::Zero();
  bool grasp_committed_ = false;
  int64_t attach_time_us_ = -1;
  double box_clear_s_ = 0.0;
  double box_clear_max_s_ = 0.0;
  bool box_on_support_ = true;
  bool chassis_touched_floor_ = false;
  bool carrier_holding_ = false;
  double carrier_yaw_rad_ = 0.0;  // the held box's yaw (config box_yaw_rad, turned toward the robot)
  int64_t carrier_time_us_ = 0;   // the carrier's own timeline: it stands still while kept clear
};

}  // namespace fogbot::sim
