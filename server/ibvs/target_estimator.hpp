#pragma once
// The target estimate the pickup law servos on: the newest sighting of the tag, brought to the newest
// odometry instant (the robot's own motion since capture removed by odometry, the target's by a
// constant-velocity Kalman prediction), and the delay that remains for the gain schedule.
// docs/ibvs.md, "Delay: measuring, compensating, scheduling".
//
// Pure: times are arguments (server monotonic clock, microseconds). A copyable value.
#include <cstdint>
#include <optional>

#include <Eigen/Core>

#include "server/ibvs/geometry.hpp"
#include "server/ibvs/kalman.hpp"
#include "server/ibvs/motion_history.hpp"
#include "server/ibvs/pickup_config.hpp"

namespace fogbot::server::ibvs {

/// What the camera is estimated to see at reference_us, and how the target moves.
struct TargetEstimate {
  bool valid = false;            // false: no sighting, or the predicted tag is at or behind the camera
  Features features;             // what the camera sees (estimated) at reference_us
  Eigen::Vector3d target_velocity_camera = Eigen::Vector3d::Zero();  // feed-forward, camera frame
  int64_t reference_us = 0;      // the instant the estimate stands for
};

/// Odometry history, target tracker and the last sighting of the locked tag.
class TargetEstimator {
 public:
  /// Requires a validated config (validate(config, camera)).
  TargetEstimator(const PickupConfig& config, const CameraModel& camera);

  /// What the estimator carries from one step to the next, as plain data (the configuration apart).
  struct State {
    MotionHistory::State history;
    TargetTracker::State tracker;
    bool has_sighting = false;
    Features last_sighting{};  // meaningful only with has_sighting
    std::optional<TagPlace> place;  // kept across tracker resets; cleared by forget_target
  };
  State state() const;
  /// Continues from a snapshot (see MotionHistory::restore and TargetTracker::restore).
  void restore(const State& state);

  /// Adds an odometry sample (strictly increasing time, finite); false if it was refused.
  bool add_motion(const RobotMotion& motion);
  /// Fuses a visible detection of the locked tag (finite, size > 0) into the tracker and keeps it as the
  /// last sighting. `capture_pose` is the robot's pose at the capture time; the return value says how
  /// the odometry history answered that lookup.
  PoseLookup add_sighting(const Features& features, RobotPose& capture_pose);
  /// Forgets the target's motion (the tracker restarts at the next sighting).
  void reset_tracker();
  /// Forgets the sighting and the target's motion; the odometry history is kept.
  void forget_target();

  /// A sighting since forget_target().
  bool has_sighting() const { return has_sighting_; }
  /// The last sighting as measured; meaningful only if has_sighting().
  const Features& last_sighting() const { return last_sighting_; }
  RobotPose newest_pose() const { return history_.newest_pose(); }
  /// Where the tag was at the last sighting (the tracker's filtered position, which a lost tag's
  /// tracker reset does not forget) and its normal: the corners' angle off the normal where they
  /// gave one (not 0, a side without a magnitude), averaged over sightings (each moves it kNormalBlend of the way), else the first
  /// sighting's line of sight. nullopt before any sighting since forget_target().
  const std::optional<TagPlace>& tag_place() const { return place_; }

  /// The estimate at now_us. With prediction on, a tracker and odometry no older than frame_timeout_us:
  /// the tracker's target seen from the newest odometry pose, at the newest odometry instant (a target
  /// slower than max_target_speed_mps is not extrapolated), with its velocity for feed-forward. Else the
  /// raw last sighting at its capture time.
  TargetEstimate estimate(int64_t now_us) const;
  /// The delay the law acts with (seconds): the age of the information at now_us, plus half the round
  /// trip (the command's downlink), plus the robot's response lag.
  double delay_s(int64_t now_us, int64_t reference_us, int64_t round_trip_us) const;
  /// The tracker has a velocity (3 updates) over max_target_speed_mps: the target is moving.
  bool target_moving() const;
  /// The tracker has a velocity (3 updates) and its horizontal speed is at most max_target_speed_mps:
  /// slow enough to commit to.
  bool target_slow() const;
  /// Horizontal speed of the tracked target (0 without a tracker).
  double target_speed_mps() const;
  /// For a moving target, the side the tracker predicts it on now: +1 (left) or -1 (right); 0 for a
  /// slow one, one predicted straight ahead, or without prediction, tracker or odometry.
  double predicted_side(int64_t now_us) const;

 private:
  PickupConfig config_;
  CameraModel camera_;
  MotionHistory history_;
  TargetTracker tracker_;
  bool has_sighting_ = false;
  Features last_sighting_{};
  std::optional<TagPlace> place_;
};

/// Moves every time of the estimator's state by delta_us: the odometry samples', the tracker's and
/// the last sighting's capture_us (when there is one).
void shift_times(TargetEstimator::State& state, int64_t delta_us);

}  // namespace fogbot::server::ibvs
