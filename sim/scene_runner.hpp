// Scripted scenes for fogbot-sim and the tests: builds a SceneConfig by name, runs it headless and
// summarises the run. The scripts use only RobotState (what the robot itself knows) to decide.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string>

#include "sim/world.hpp"

namespace fogbot::sim {

enum class SceneKind : uint8_t { balance, push, pickup, carrier };

/// Parses "balance" | "push" | "pickup" | "carrier"; false on anything else.
bool parse_scene_kind(const std::string& text, SceneKind& kind);
const char* to_string(SceneKind kind);

struct SceneRunOptions {
  SceneKind kind = SceneKind::balance;
  double duration_s = 20.0;  ///< (0, 36000]
  uint64_t seed = 1;
  double push_ns = 5.0;              ///< push scene: impulse of each random push
  double push_interval_s = 4.0;      ///< push scene: mean interval (uniform +-25 %)
  double slope_rad = 0.0;
  double floor_friction = 1.0;
  double box_extra_mass_kg = 0.0;
  bool dodge = false;                ///< carrier scene: the carrier moves the box after the commit
  bool camera = false;               ///< render frames at 15 Hz (always on with dump_frames_dir)
  std::string dump_frames_dir;       ///< write PNG frames here when not empty
  BalanceLaw law = BalanceConfig{}.law;  ///< the balance controller's law (docs/sim.md, step 5)
  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

/// The scene's configuration (robot, box, carrier, faults) for the options.
SceneConfig make_scene_config(const SceneRunOptions& options);

struct SceneReport {
  std::string scene;
  uint64_t seed = 0;
  std::string balance_law;  ///< to_string(BalanceLaw)
  double simulated_s = 0.0;
  double wall_s = 0.0;
  double real_time_factor = 0.0;
  bool fallen = false;
  double max_tilt_rad = 0.0;
  uint64_t pushes = 0;
  double final_x_m = 0.0, final_y_m = 0.0, final_yaw_rad = 0.0;
  double odom_x_m = 0.0, odom_y_m = 0.0;
  bool grasp_attempted = false;
  bool box_attached = false;
  double box_clear_max_s = 0.0;
  bool pickup_succeeded = false;  ///< box clear of its support >= 2 s and the robot upright
  uint64_t grasps_failed = 0;
  uint64_t frames = 0;
  uint64_t frames_written = 0;
  std::string final_arm_phase;

  std::string to_json() const;
};

/// Runs the scene; one line per notable event goes to `log`.
SceneReport run_scene(const SceneRunOptions& options, std::ostream& log);

}  // namespace fogbot::sim
