#pragma once
// The paper's three-phase pickup law (Tian et al., Sec. "IBVS implementations for automatic box
// pickup") on one target estimate: phase 1 (Phase::approach) servos the centre line x and the size with
// forward speed and yaw, phase 2 (Phase::align_height) servos x, y and size with the knees as well,
// and phase 3 (Phase::grasp) is committed to after dwell_steps in-tolerance steps on fresh frames.
// The velocities are servo_velocity's v = L_s+ (-lambda e - e_dot_target) (interaction.hpp), with
// lambda scheduled against the delay (gain_schedule.hpp). docs/ibvs.md, "Phases".
//
// Pure: no clock (the delay is an argument). A copyable value; its only state is the dwell count.
#include <Eigen/Core>

#include "server/ibvs/geometry.hpp"
#include "server/ibvs/pickup_command.hpp"
#include "server/ibvs/pickup_config.hpp"
#include "server/ibvs/pickup_phase.hpp"

namespace fogbot::server::ibvs {

class ThreePhaseLaw {
 public:
  /// One step's inputs.
  struct Input {
    Phase phase = Phase::approach;  // approach or align_height
    Features features;              // the estimate the law servos on (TargetEstimate::features)
    Eigen::Vector3d target_velocity_camera = Eigen::Vector3d::Zero();  // feed-forward, camera frame
    double delay_s = 0;             // the delay the gain is scheduled for
    bool coasting = false;          // frames came since the last sighting: the estimate is a prediction
    bool target_slow = false;       // the tracker's target is slow enough to commit to
    double target_speed_mps = 0;    // the tracker's target speed (0 before it has one)
  };
  /// One step's outputs. Entering Phase::grasp is the commit: zero velocity, grasp requested.
  struct Output {
    PickupCommand command;
    Phase phase = Phase::approach;  // approach, align_height or grasp
    Reason reason = Reason::centring;
    double error_x_px = 0;          // e = s - s* in pixels
    double error_y_px = 0;
    double error_size_px = 0;
    double lambda_per_s = 0;        // the gain used
    double steer_x_px = 0;          // phase 1's offset of the tag toward the normal (0: none)
  };

  /// Requires a validated config (validate(config, camera)).
  ThreePhaseLaw(const PickupConfig& config, const CameraModel& camera);

  /// Phase transitions, dwell and commit, then the servo command of the (new) phase, saturated.
  Output step(const Input& input);
  /// Servoing (re)starts: no dwell steps counted.
  void restart() { dwell_count_ = 0; }
  int dwell_count() const { return dwell_count_; }

  /// The law's only state (it holds no times).
  struct State {
    int dwell_count = 0;
  };
  State state() const { return State{dwell_count_}; }
  void restore(const State& state) { dwell_count_ = state.dwell_count; }

 private:
  /// Phase 1's offset of s*_x, in pixels, for the features' angle off the tag's normal.
  double normal_steer_px(const Features& f) const;

  PickupConfig config_;
  CameraModel camera_;
  int dwell_count_ = 0;
};

}  // namespace fogbot::server::ibvs
