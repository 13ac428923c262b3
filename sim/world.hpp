// The simulated robot: an ODE model of an Igor-like two-wheeled, two-legged, two-armed robot on a
// ground plane with a table, a tagged box and an optional carrier, driven by the 200 Hz low-level
// controller (BalanceController) that sees only sensor readings. Physics runs at 1 kHz.
// Headless, deterministic for a seed. See docs/sim.md.
//
// World runs the step; its parts, in sim/world/, each do one job on the ODE scene: ode_scene
// (bodies, joints, geoms), servos (actuators), contacts (collisions, the box's sleep), sensor_model
// (encoders, IMU), grasp_aid (the box attached to the hands), carried_box (the carrier's hold),
// faults (pushes, slope, box mass), ground_truth, renderer_views (camera pose, scene for the renderer).
#pragma once

#include <cstdint>
#include <memory>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "sim/balance_law.hpp"
#include "sim/balancer_types.hpp"
#include "sim/camera/renderer.hpp"
#include "sim/robot_model.hpp"
#include "sim/scene_config.hpp"

namespace fogbot::sim {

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
  bool second_box_present = false;   ///< SceneConfig::second_box, fixed at second_box_position_m
  Eigen::Vector3d second_box_position_m = Eigen::Vector3d::Zero();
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

/// One simulated scene: the robot, its controller, the box and its supports, the camera. Not thread
/// safe; every world in a process behaves the same for the same configuration and calls.
class World {
 public:
  /// Throws std::invalid_argument naming the first bad field of the configuration.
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
  // Each ignores a value that is not finite, and the first four one outside the range given.
  /// An impulse on the chassis centre, spread over 10 ms (replaces a push in progress).
  void push(const Eigen::Vector3d& impulse_ns);
  /// The floor's friction with the wheels, the chassis and the box, [0.05, 5].
  void set_floor_friction(double mu);
  /// The floor's slope, rising towards +x, [-0.35, 0.35] rad.
  void set_slope(double slope_rad);
  /// Adds [0, 10] kg to the box (none without a box).
  void add_box_mass(double mass_kg);
  /// Replaces the IMU's biases (in config().imu too).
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
  struct Parts;  // the ODE scene and the parts acting on it (world.cpp)
  void physics_step();
  void control_tick();

  SceneConfig config_;
  BalanceController controller_;
  std::unique_ptr<Parts> parts_;
  std::unique_ptr<CameraRenderer> renderer_;
  BalancerCommand command_{};
  bool arm_unseen_ = false;  // command_.arm is a new action no controller tick has seen yet
  ActuatorCommand actuators_{};
  WorldCounters counters_{};
  int64_t time_us_ = 0;
  int64_t physics_time_us_ = 0;
  int64_t next_control_us_ = 0;
  int64_t next_frame_us_ = 0;
  bool grasp_committed_ = false;        // the arm sequencer started the grasp now under way
  bool chassis_touched_floor_ = false;  // ever: the robot fell
};

}  // namespace fogbot::sim
