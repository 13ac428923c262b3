// A kinematic carrier (a person) who holds the box at a height and walks a path of waypoints.
// Pure logic: position as a function of time (now_us); the World moves the box with it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include <Eigen/Core>

namespace fogbot::sim {

struct CarrierConfig {
  static constexpr size_t kMaxWaypoints = 32;
  static std::array<Eigen::Vector2d, kMaxWaypoints> zero_waypoints() {
    std::array<Eigen::Vector2d, kMaxWaypoints> zero;
    zero.fill(Eigen::Vector2d::Zero());
    return zero;
  }
  /// Box centre positions (x, y) in the world frame; the first is the start. All zero unless set
  /// (an Eigen vector's own default constructor leaves it uninitialised, `{}` included).
  std::array<Eigen::Vector2d, kMaxWaypoints> waypoints = zero_waypoints();
  size_t waypoint_count = 1;
  double speed_mps = 0.5;          ///< walking speed, [0.05, 2]
  double dwell_s = 2.0;            ///< pause at each waypoint, [0, 60]
  double hold_height_m = 0.60;     ///< box centre height, (0.2, 1.5]
  /// Seeded random path: replaces waypoints[1..] by `random_waypoints` points drawn uniformly in
  /// [x_min, x_max] x [y_min, y_max], each leg at a speed drawn in [speed_min, speed_max].
  bool random_path = false;
  size_t random_waypoints = 4;
  double x_min_m = 1.0, x_max_m = 3.0, y_min_m = -1.0, y_max_m = 1.0;
  double speed_min_mps = 0.3, speed_max_mps = 1.0;
  /// The paper's failure case: once the robot commits to the grasp, the carrier moves the box by
  /// dodge_offset_m (world x, y) after dodge_delay_s, at speed_mps.
  bool dodge_on_grasp = false;
  double dodge_delay_s = 0.5;
  Eigen::Vector2d dodge_offset_m{0.0, 0.5};
  /// The carrier lets go this long after the robot's hands attached to the box.
  double release_after_attach_s = 0.5;
  /// A person handing the box over turns its tag face toward the robot at up to this yaw rate
  /// (rad/s, [0, 6]); 0 keeps the box's yaw fixed in the world (the tag looks along -x).
  double face_robot_radps = 1.0;
  /// A person does not walk into the robot: the walk pauses while its next step would bring the box
  /// centre closer than this to the robot's axle midpoint (horizontal metres, [0, 2]; 0: walks
  /// through). 0.55 m puts the tag 0.3 m from the camera, closer than the 0.45 m grasp spot.
  double keep_clear_m = 0.55;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

class Carrier {
 public:
  Carrier(const CarrierConfig& config, uint64_t seed);

  /// Box centre position (world) at now_us (time since the scene started).
  Eigen::Vector3d box_position(int64_t now_us) const;
  /// Starts the dodge (if configured) at now_us; later calls are ignored.
  void on_grasp_committed(int64_t now_us);
  bool dodging() const { return dodge_start_us_ >= 0; }
  size_t waypoint_count() const { return count_; }
  const Eigen::Vector2d& waypoint(size_t i) const { return points_[i]; }
  const CarrierConfig& config() const { return config_; }

 private:
  CarrierConfig config_;
  std::array<Eigen::Vector2d, CarrierConfig::kMaxWaypoints> points_{};
  std::array<double, CarrierConfig::kMaxWaypoints> leg_speed_mps_{};
  size_t count_ = 0;
  int64_t dodge_start_us_ = -1;
};

}  // namespace fogbot::sim
