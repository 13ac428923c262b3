#pragma once
// The cloud IBVS pickup controller (Tian et al., Sec. "IBVS implementations for automatic box
// pickup"): phase 1 drives and turns until the tag lies on the vertical centre line with the target
// size, phase 2 adjusts the height with the knees until the tag is centred, phase 3 commits to the
// hard-coded grasp. On top of the paper: the gain is scheduled against the measured delay, the
// measurement is brought to the newest odometry instant, a moving target is predicted, a lost tag is
// coasted then searched for, and a box moved during the grasp is detected and retried. docs/ibvs.md.
//
// PickupController takes the inputs (bounded, refused ones counted), keeps the tag's liveness
// (coasting, lost, no frames), sequences the phases and composes the units that decide:
//   TargetEstimator  the estimate at now and its delay     (target_estimator.hpp)
//   ThreePhaseLaw    phases 1 and 2, dwell and commit      (three_phase_law.hpp)
//   GraspSupervisor  phase 3, retries and back-off         (grasp_supervisor.hpp)
//   TagSearch        what to do while the tag is lost      (tag_search.hpp)
//
// Pure logic: the caller passes every time (server monotonic clock, microseconds) and calls step() at
// rate_hz. Nothing here blocks, allocates after construction, or reads a clock. A copyable value (no
// pointers into itself): a copy continues exactly as the original would.
#include <array>
#include <climits>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "server/ibvs/geometry.hpp"
#include "server/ibvs/grasp_supervisor.hpp"
#include "server/ibvs/pickup_command.hpp"
#include "server/ibvs/pickup_config.hpp"
#include "server/ibvs/pickup_phase.hpp"
#include "server/ibvs/tag_search.hpp"
#include "server/ibvs/target_estimator.hpp"
#include "server/ibvs/three_phase_law.hpp"

namespace fogbot::server::ibvs {

/// What the controller is doing, for the operator and the wire.
struct PickupStatus {
  Phase phase = Phase::idle;
  int tag_id = -1;
  double size_px = 0;         // estimate the law used (compensated / predicted when predict is on)
  double target_size_px = 0;
  double error_x_px = 0;
  double error_y_px = 0;
  double error_size_px = 0;
  double centre_x_px = 0;     // estimate the law used
  double centre_y_px = 0;
  double lambda_used = 0;
  double steer_x_px = 0;      // phase 1's offset of the tag toward the tag's normal (0: none)
  double delay_s = 0;         // the delay the gain was scheduled for
  double elapsed_s = 0;
  double target_speed_mps = 0;
  const char* reason = "";
  Reason reason_code = Reason::not_started;
  const char* last_failure = "";  // why the last grasp attempt was abandoned ("" if none)
  std::optional<Reason> last_failure_code;  // its code (none if none)
  int retries = 0;
};

/// Inputs that were refused or approximated, for logs and tests.
struct PickupCounters {
  uint64_t features_accepted = 0;
  uint64_t features_not_visible = 0;
  uint64_t features_other_tag = 0;
  uint64_t features_invalid = 0;       // non-finite or size <= 0
  uint64_t features_out_of_order = 0;
  uint64_t features_dropped_full = 0;  // pending queue full
  uint64_t motion_rejected = 0;
  uint64_t pose_not_covered = 0;       // capture time outside the odometry history
  uint64_t grasp_results_unexpected = 0;
  uint64_t steps = 0;
};

class PickupController {
 public:
  /// Validates both (std::invalid_argument naming the field).
  PickupController(const PickupConfig& config, const CameraModel& camera);

  /// Operator start: begins phase 1 (or restarts from any phase). tag_id: the tag to servo on, as
  /// the operator named it (`pickup start TAG`); -1 (none named) takes the configuration's
  /// target_tag_id, and when that is -1 too the first tag accepted after the start (the caller offers
  /// the largest in view: detection_mapping.hpp). Either way the controller follows that one tag only
  /// until the pickup ends; a restart chooses again.
  void start(int64_t now_us, int tag_id = -1);
  /// Operator cancel: back to idle with a zero command.
  void cancel(int64_t now_us);
  /// The newest detection of the target tag in one frame, or !visible when it was not found.
  void on_features(const Features& features);
  /// Odometry telemetry, strictly increasing time_us.
  void on_robot_motion(const RobotMotion& motion);
  /// The robot's report of the grasp it was asked for.
  void on_grasp_result(bool succeeded, int64_t now_us);
  /// The robot reports its hands closed on the box: from now on the box moves with the hands (it is
  /// being lifted), so the "box moved" check of this grasp attempt ends.
  void on_hands_closed();
  /// Measured round trip (e.g. ping/pong); half of it is taken as the command's downlink delay.
  void set_round_trip_us(int64_t rtt_us);
  /// One control period. Zero command unless servoing.
  PickupCommand step(int64_t now_us);

  PickupStatus status() const { return status_; }
  const PickupCounters& counters() const { return counters_; }
  const PickupConfig& config() const { return config_; }

  static constexpr size_t pending_capacity = 16;

  /// Everything the controller carries from one step to the next, as plain data, without the
  /// configuration: a checkpoint restored into a controller of the same configuration continues bit
  /// for bit as this one would (docs/fleet.md, "The pickup checkpoint"). status.reason and
  /// status.last_failure are not read back: restore() re-derives them from reason_code and
  /// last_failure_code.
  struct State {
    Phase phase = Phase::idle;
    PickupStatus status;
    PickupCounters counters;
    TargetEstimator::State estimator;
    ThreePhaseLaw::State law;
    GraspSupervisor::State grasp;
    TagSearch::State search;
    std::array<Features, pending_capacity> pending{};
    size_t pending_count = 0;
    int64_t newest_arrived_capture_us = INT64_MIN;  // INT64_MIN: nothing arrived since start
    int64_t start_us = 0;
    int64_t rtt_us = 0;
    int locked_tag_id = -1;
    int64_t newest_frame_capture_us = 0;
    int64_t lost_since_us = INT64_MIN;  // INT64_MIN: lost before any sighting
  };
  State state() const;
  /// Continues from a snapshot under this controller's configuration (target_size_px in the status
  /// is the configuration's). At most pending_capacity pending frames are read.
  void restore(const State& state);

 private:
  /// step() without the pending abort: the phase's command.
  PickupCommand step_phases(int64_t now_us);
  void process_pending();
  void process_one(const Features& features);
  /// Phases 1 and 2: the tag's liveness first (waiting, coasting, lost), then the law. A zero command
  /// unless the law or the search gives one.
  PickupCommand servo(int64_t now_us);
  /// The tag is lost: the search starts from the last estimate the law used and the tracker's
  /// prediction, or waits.
  void begin_search(int64_t now_us, bool after_occlusion);
  /// One period of the search (an occlusion wait that is over starts it).
  PickupCommand search_step(int64_t now_us);
  void fail_or_retry(int64_t now_us, Reason why);
  /// When the first scan for a tag never seen begins: the first step after coast + frame time-out.
  int64_t first_scan_us() const { return start_us_ + config_.coast_us + config_.frame_timeout_us; }
  void set_phase(Phase phase, Reason reason);
  void set_reason(Reason reason);

  PickupConfig config_;
  CameraModel camera_;
  TargetEstimator estimator_;
  ThreePhaseLaw law_;
  GraspSupervisor grasp_;
  TagSearch search_;
  PickupCounters counters_;
  PickupStatus status_;

  std::array<Features, pending_capacity> pending_{};
  size_t pending_count_ = 0;
  int64_t newest_arrived_capture_us_ = INT64_MIN;  // ordering of on_features

  Phase phase_ = Phase::idle;
  int64_t start_us_ = 0;
  int64_t rtt_us_ = 0;
  int locked_tag_id_ = -1;
  int64_t newest_frame_capture_us_ = 0;  // visible or not
  int64_t lost_since_us_ = 0;            // capture time of the last sighting when the tag was lost
};

/// Moves every absolute time of the controller's state by delta_us (a checkpoint written on another
/// node's clock): start_us, newest_frame_capture_us, newest_arrived_capture_us and lost_since_us
/// (INT64_MIN stays), the pending frames' capture_us, and the units' (shift_times of TargetEstimator,
/// GraspSupervisor and TagSearch). Durations (rtt_us, the status's elapsed_s and delay_s) do not move.
void shift_times(PickupController::State& state, int64_t delta_us);

}  // namespace fogbot::server::ibvs
