#pragma once
// Supervision of the paper's phase 3 (the committed grasp) and of its retries: whether the box moved
// during the grasp (the paper's failure case), the grasp time-out, the bounded retries, the back-off
// before a new approach, and the one-off abort of a grasp the robot may still be running.
// docs/ibvs.md, "The box moved during the grasp".
//
// Pure: times are arguments, the robot's pose comes from odometry. A copyable value.
#include <cstdint>
#include <optional>

#include "server/ibvs/geometry.hpp"
#include "server/ibvs/pickup_command.hpp"
#include "server/ibvs/pickup_config.hpp"
#include "server/ibvs/pickup_phase.hpp"

namespace fogbot::server::ibvs {

class GraspSupervisor {
 public:
  /// Requires a validated config (validate(config, camera)).
  GraspSupervisor(const PickupConfig& config, const CameraModel& camera);

  /// A new pickup: no retries used, no moved frames counted.
  void restart();
  /// Phase 3 begins at now_us: the grasp's clock starts, the hands are open, no moved frames yet.
  void commit(int64_t now_us);
  /// A visible sighting of the tag during the grasp, taken at capture_pose; the robot is at newest_pose
  /// now. Frames captured after the commit, before the hands close, are brought to now (for any motion
  /// still in flight) and counted when out of box_moved_factor times the lateral and size tolerances.
  void on_sighting(const Features& features, const RobotPose& capture_pose,
                   const RobotPose& newest_pose);
  /// The hands closed on the box: it now moves with them, so this attempt's moved check ends.
  void on_hands_closed();
  /// The reason to abandon the grasp at now_us, if any: box_moved (box_moved_frames consecutive frames
  /// out), else grasp_timeout (no report within grasp_timeout_us of the commit).
  std::optional<Reason> check(int64_t now_us) const;

  /// The grasp failed at now_us with the robot at `pose`: true if a retry is left (counted; the
  /// back-off begins there), false if retries are exhausted (the grasp is aborted once more).
  bool retry(int64_t now_us, const RobotPose& pose);

  /// One period of the back-off: reverse at backoff_speed_mps with abort_grasp set, until
  /// backoff_distance_m by odometry or the time bound (reversed_enough with 1 s of slack).
  struct BackOffStep {
    PickupCommand command;
    bool finished = false;    // reversed far enough: approach again (zero command this step)
    bool first_step = false;  // the step that decided to back off (its reason stays the cause)
  };
  BackOffStep back_off(int64_t now_us, const RobotPose& pose, int64_t round_trip_us);

  /// The robot may be running a grasp that must stop (a cancel or restart during grasp or back-off):
  /// the next step carries abort_grasp once.
  void request_abort() { abort_once_ = true; }
  /// Whether an abort is pending; clears it.
  bool take_abort();

  int retries() const { return retries_; }
  int box_moved_count() const { return box_moved_count_; }
  bool hands_closed() const { return hands_closed_; }

  /// What the supervisor carries from one step to the next, as plain data (the configuration apart).
  struct State {
    int retries = 0;
    int64_t grasp_since_us = 0;
    int box_moved_count = 0;
    bool hands_closed = false;
    int64_t backoff_since_us = 0;
    RobotPose backoff_start_pose{};
    bool abort_once = false;
  };
  State state() const;
  void restore(const State& state);

 private:
  PickupConfig config_;
  CameraModel camera_;
  int retries_ = 0;
  int64_t grasp_since_us_ = 0;
  int box_moved_count_ = 0;
  bool hands_closed_ = false;  // this grasp attempt's hands are on the box
  int64_t backoff_since_us_ = 0;
  RobotPose backoff_start_pose_{};
  bool abort_once_ = false;
};

/// Moves the supervisor's times (grasp_since_us, backoff_since_us) by delta_us.
void shift_times(GraspSupervisor::State& state, int64_t delta_us);

}  // namespace fogbot::server::ibvs
