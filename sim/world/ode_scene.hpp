// Internal to World: the ODE objects of one world and how they are built from a SceneConfig. The
// robot is 7 bodies (chassis; one thigh and one shin body for both legs, which move together; two
// wheels; two arms on two-axis shoulders with a spherical hand each), plus the box, a static table
// top and the floor plane. The geoms are in no space: contacts.hpp collides the pairs that matter.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include <Eigen/Core>
#include <ode/ode.h>

#include "sim/kinematics.hpp"
#include "sim/scene_config.hpp"

namespace fogbot::sim::world_internal {

/// The physics step: 1 kHz.
inline constexpr int64_t kPhysicsStepUs = 1000;
inline constexpr double kPhysicsStepS = 1e-3;

/// Owns the ODE world, its bodies, joints and geoms (destroyed with it). The robot and the box are
/// added by build_robot() and build_box().
struct OdeScene {
  /// The world, its contact group and solver settings, and the floor plane.
  explicit OdeScene(int solver_iterations);
  ~OdeScene();
  OdeScene(const OdeScene&) = delete;
  OdeScene& operator=(const OdeScene&) = delete;

  dWorldID world = nullptr;
  dJointGroupID contacts = nullptr;  ///< emptied after every step
  dBodyID chassis = nullptr, thigh = nullptr, shin = nullptr, box = nullptr;
  std::array<dBodyID, 2> wheel{}, arm{};  ///< [0] left, [1] right
  dJointID hip = nullptr, knee = nullptr;
  std::array<dJointID, 2> wheel_joint{}, shoulder{};
  dGeomID ground = nullptr, chassis_geom = nullptr, box_geom = nullptr, table_top = nullptr;
  std::array<dGeomID, 2> wheel_geom{}, hand_geom{};
  Eigen::Vector3d gravity_mps2 = Eigen::Vector3d::Zero();  ///< as last given to set_gravity()
  double box_mass_kg = 0.0;
  Eigen::Vector3d table_centre_m = Eigen::Vector3d::Zero();  ///< centre of the table's top surface
  double table_yaw_rad = 0.0;
  /// The fixed second box and its table (SceneConfig::second_box): static geoms, no bodies.
  dGeomID second_box_geom = nullptr, second_table_top = nullptr;
  Eigen::Vector3d second_box_centre_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d second_table_centre_m = Eigen::Vector3d::Zero();  ///< its top surface's centre

  /// Measured shoulder angles of arm i (conventions in robot_model.hpp).
  ArmAngles arm_angles(size_t i) const;
  double hip_angle() const;
  double knee_angle() const;
  /// The midpoint of the wheel centres: where a person sees the robot (SceneConfig::robot_start).
  Eigen::Vector3d axle_midpoint_m() const;
  /// The centre of hand i's sphere, arm_length_m from the shoulder.
  Eigen::Vector3d hand_position_m(size_t i, double arm_length_m) const;

  void set_gravity(const Eigen::Vector3d& gravity);
  /// One QuickStep of dt_s, then the step's contacts are dropped. QuickStep reorders constraints with
  /// ODE's process-global random generator: each scene keeps its own sequence of it, so that worlds
  /// in one process do not perturb each other (determinism per seed).
  void solve(double dt_s);

  unsigned long ode_random_seed = 0;  ///< this scene's state of ODE's generator between steps
};

/// The robot's joint angles at the start, which its servos are first told to hold.
struct StartPose {
  double hip_rad = 0.0;
  double knee_rad = 0.0;
};

/// Builds the robot at config.robot_start and config.start_height_m, arms at the controller's idle
/// pose, pitched about the axle so that its CoM (eq. 1 at the start pose) stands straight above the
/// wheel centres.
StartPose build_robot(OdeScene& scene, const SceneConfig& config);

/// Builds the box of config.box (not for BoxPlacement::none). On the table the box rests on the top,
/// disabled (asleep, contacts.hpp) until the robot comes near; `held_at` (BoxPlacement::carrier) is
/// where the carrier holds it, and it is built kinematic there.
void build_box(OdeScene& scene, const SceneConfig& config, const std::optional<Eigen::Vector3d>& held_at);

/// Builds config.second_box (when set): the box and its table top as static geoms at the first box's
/// height (box_height_m), the table placed under it as build_box places the first one's.
void build_second_box(OdeScene& scene, const SceneConfig& config);

}  // namespace fogbot::sim::world_internal
