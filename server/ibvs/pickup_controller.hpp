#pragma once
// The cloud IBVS pickup controller (Tian et al., Sec. "IBVS implementations for automatic box
// pickup"): phase 1 drives and turns until the tag lies on the vertical centre line with the target
// size, phase 2 adjusts the height with the knees until the tag is centred, phase 3 commits to the
// hard-coded grasp. On top of the paper: the gain is scheduled against the measured delay, the
// measurement is brought to the newest odometry instant, a moving target is predicted, a lost tag is
// coasted then waited for, and a box moved during the grasp is detected and retried. docs/ibvs.md.
//
// Pure logic: the caller passes every time (server monotonic clock, microseconds) and calls step() at
// rate_hz. Nothing here blocks, allocates after construction, or reads a clock.
#include <array>
#include <cstdint>

#include "server/ibvs/geometry.hpp"
#include "server/ibvs/kalman.hpp"
#include "server/ibvs/motion_history.hpp"

namespace fogbot::server::ibvs {

enum class Phase : uint8_t {
  idle,          // not started, or cancelled
  approach,      // phase 1: centre line and size
  align_height,  // phase 2: height (while still holding centre line and size)
  grasp,         // phase 3: committed, zero velocity, grasp requested, waiting for the robot's report
  done,          // the robot reported a successful grasp
  failed,        // retries exhausted or timed out
  lost,          // tag lost beyond the coast time: zero command, waiting for it to reappear
  back_off,      // retry: reversing before a new approach
};
const char* to_string(Phase phase);

/// Why the controller is doing what it does, for the operator.
enum class Reason : uint8_t {
  not_started,
  cancelled,
  waiting_for_tag,
  centring,          // phase 1 servoing
  aligning_height,   // phase 2 servoing
  dwelling,          // within tolerance, counting dwell steps
  target_moving,     // within tolerance but the target is not slow enough to commit
  coasting,          // tag not seen, servoing on the prediction
  lost_waiting,      // tag lost beyond coast_us: stopped
  searching,         // tag left the image by a side or came too close: turning / reversing to find it
  no_frames,         // no frame at all for too long: stopped
  grasp_requested,
  grasp_succeeded,
  grasp_failed,
  grasp_timeout,
  box_moved,         // the tag left the tolerance during the grasp (the paper's failure case)
  backing_off,
  retries_exhausted,
  pickup_timeout,
  bad_estimate,      // the predicted tag is at or behind the camera: stopped
};
const char* to_string(Reason reason);

/// All tunables; defaults are the paper's robot and the ANCHORS figures (docs/ibvs.md, "Parameters").
struct PickupConfig {
  double tag_size_m = 0.16;
  double target_size_px = 192;  // 600 px * 0.16 m / 0.5 m: the tag's size at the grasp spot
  double target_x_px = 319.5;   // where the tag centre must be at the grasp spot (image centre)
  double target_y_px = 239.5;
  double tolerance_x_px = 10;
  double tolerance_y_px = 10;
  double tolerance_size_px = 7.5;  // about 4 % of 192 px
  double lambda_per_s = 1.25;      // nominal gain: critically damped at 5 Hz with one period of delay
  double rate_hz = 5;
  int64_t coast_us = 600'000;             // servo on the prediction this long after the last sighting
  int64_t frame_timeout_us = 1'500'000;   // no frame at all (visible or not) this long: lost
  // Search after the coast. Which side first: the side the tracker predicts a moving tag on now,
  // else where the last estimate left (its box within edge_margin_px of the left or right edge),
  // else, after an occlusion, the side it was more than a tolerance off centre, else left. Bigger
  // than search_too_close_factor times the target size -> reverse up to search_reverse_m, first when
  // the side is unknown, else while turning. A slow tag that vanished mid-image (an occlusion) is
  // waited for in place for occlusion_wait_us, then searched, reversing if it was over half the
  // target size (to widen the view). The turn sweeps: search_sweep_rad toward the first side, back
  // across the start heading to search_sweep_rad on the other side, then on round that way. A search
  // ends after search_timeout_us in "lost, waiting" (0: no search).
  int64_t occlusion_wait_us = 1'500'000;
  double search_yaw_rate_radps = 0.5;
  double search_sweep_rad = 1.0;
  int64_t search_timeout_us = 20'000'000;
  // 0.75: the tag nearer than 0.6 m (213 px target at 0.45 m), where the view is only +-0.34 m wide.
  // At 1.3 a robot that coasted up to a person standing 0.3 m from the camera turned in place there,
  // and passed the tag, too close to detect, twice (a traced carrier trial).
  double search_too_close_factor = 0.75;
  double search_reverse_m = 1.0;
  double search_reverse_speed_mps = 0.35;
  double max_linear_mps = 0.4;
  double max_yaw_rate_radps = 0.8;
  double max_height_rate_mps = 0.1;
  int dwell_steps = 3;                    // consecutive in-tolerance steps before committing
  double commit_fraction = 0.7;  // commit only within this fraction of the tolerances (noise margin)
  int max_retries = 2;
  bool predict = true;        // odometry compensation + target prediction (+ feed-forward); only
                              // while odometry is fresher than frame_timeout_us
  bool schedule_gain = true;  // gain scheduled against the measured delay
  bool feed_forward = true;   // cancel the predicted target motion (needs predict)
  int target_tag_id = -1;     // -1: the first visible tag after start is locked on
  double max_target_speed_mps = 0.05;  // "the target is slow" for committing
  double edge_margin_px = 40;          // slow down when the tag's box is closer than this to an edge
  double fallback_factor = 3;          // align_height -> approach when x or size error > factor * tol
  double box_moved_factor = 2;         // during grasp: error > factor * tol on box_moved_frames frames
  int box_moved_frames = 2;
  double backoff_distance_m = 0.25;
  double backoff_speed_mps = 0.15;
  int64_t grasp_timeout_us = 15'000'000;
  int64_t pickup_timeout_us = 180'000'000;
  int64_t default_round_trip_us = 200'000;  // until set_round_trip_us() is called
  int64_t robot_response_us = 150'000;  // the robot's velocity response lag, added to the loop delay
  double pixel_noise_px = 1.0;              // detection noise, for the tracker's measurement variance
  double target_accel_noise_mps2 = 0.5;     // a person carrying the box
  double max_target_speed_estimate_mps = 1.0;  // feed-forward is clamped to this
};

/// Throws std::invalid_argument with the offending field unless the config is consistent.
void validate(const PickupConfig& config, const CameraModel& camera);

/// What the controller asks of the robot for one step.
struct PickupCommand {
  float linear_mps = 0;
  float yaw_rate_radps = 0;
  float height_rate_mps = 0;
  bool grasp = false;        // level-triggered: true on every step of phase 3 until the report arrives
  bool abort_grasp = false;  // true while backing off after a box moved, and once after a cancel
};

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
  double delay_s = 0;         // the delay the gain was scheduled for
  double elapsed_s = 0;
  double target_speed_mps = 0;
  const char* reason = "";
  Reason reason_code = Reason::not_started;
  const char* last_failure = "";  // why the last grasp attempt was abandoned ("" if none)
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
  /// Validates both (std::invalid_argument).
  PickupController(const PickupConfig& config, const CameraModel& camera);

  /// Operator start: begins phase 1 (or restarts from any phase).
  void start(int64_t now_us);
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

 private:
  struct Estimate {
    bool valid = false;
    Features features;             // what the camera sees (estimated) at reference_us
    Eigen::Vector3d target_velocity_camera = Eigen::Vector3d::Zero();
    int64_t reference_us = 0;
  };

  void process_pending();
  void process_one(const Features& features);
  Estimate estimate(int64_t now_us) const;
  /// The tracker has a velocity (3 updates) over max_target_speed_mps: the target is moving.
  bool target_moving() const;
  PickupCommand servo(int64_t now_us, const Estimate& estimate);
  PickupCommand back_off(int64_t now_us);
  /// Reversing from `start` (since since_us) has covered distance_m by odometry, or has run out of
  /// time: 2 distance / speed + the round trip + slack_us.
  bool reversed_enough(const RobotPose& start, int64_t since_us, double distance_m, double speed_mps,
                       int64_t now_us, int64_t slack_us) const;
  void begin_search(int64_t now_us, bool after_occlusion);
  /// For a moving target, the side the tracker predicts it on now: +1 (left) or -1 (right); 0 for a
  /// slow one, one predicted straight ahead, or without a prediction.
  double predicted_side(int64_t now_us) const;
  void begin_turn(int64_t now_us, int stage);
  PickupCommand search(int64_t now_us);
  void grasp_checks(int64_t now_us);
  void fail_or_retry(int64_t now_us, Reason why);
  void set_phase(Phase phase, Reason reason);
  void set_reason(Reason reason);
  double delay_s(int64_t now_us, int64_t reference_us) const;
  bool in_tolerance(double ex, double ey, double es, double factor) const;

  PickupConfig config_;
  CameraModel camera_;
  MotionHistory history_;
  TargetTracker tracker_;
  PickupCounters counters_;
  PickupStatus status_;

  static constexpr size_t pending_capacity = 16;
  std::array<Features, pending_capacity> pending_{};
  size_t pending_count_ = 0;
  int64_t newest_arrived_capture_us_ = INT64_MIN;  // ordering of on_features

  Phase phase_ = Phase::idle;
  int64_t start_us_ = 0;
  int64_t rtt_us_ = 0;
  int locked_tag_id_ = -1;
  bool seen_ = false;                       // a visible frame since start / since lost
  Features last_visible_{};                 // raw
  int64_t newest_frame_capture_us_ = 0;     // visible or not
  int64_t lost_since_us_ = 0;
  int dwell_count_ = 0;
  int retries_ = 0;
  int64_t grasp_since_us_ = 0;
  int box_moved_count_ = 0;
  bool hands_closed_ = false;  // this grasp attempt's hands are on the box
  int64_t backoff_since_us_ = 0;
  RobotPose backoff_start_pose_{};
  bool abort_once_ = false;
  int64_t search_since_us_ = 0;
  double search_yaw_sign_ = 0;   // the side turned to first: +1 left, -1 right
  int search_stage_ = 0;         // 0: reversing only, 1: toward the first side, 2: back across, 3: round
  int64_t search_stage_since_us_ = 0;
  double search_heading_rad_ = 0;  // odometry heading where the turn began
  bool search_reverse_ = false;
  bool occlusion_pending_ = false;  // waiting in place; searched once occlusion_wait_us has passed
  int64_t lost_wait_since_us_ = 0;
  RobotPose search_start_pose_{};
};

}  // namespace fogbot::server::ibvs
