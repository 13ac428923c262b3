// Hard-coded arm motions (paper: phase-3 dual-arm grasp and lift, clap and "disco" presets) as
// sequences of minimum-jerk moves between shoulder key poses. Pure logic, time as an argument.
//
// Grasp: reach forward with open hands, close the hands onto the box, check the grip, lift, hold.
// The grip is sensed like a servo's effort: a hand that is blocked by the box cannot reach its closed
// target, so |measured yaw - target yaw| stays above grip_error_rad; an empty hand reaches it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "sim/balancer_types.hpp"
#include "sim/kinematics.hpp"

namespace fogbot::sim {

struct ArmMotionConfig {
  ArmAngles idle{-1.0, 0.15};         ///< raised, slightly open: out of the camera's way
  double open_yaw_rad = 0.15;         ///< hands clear of a 0.30 m box
  double closed_yaw_rad = -0.10;      ///< 0.03 m inside the box's sides: squeezes
  double reach_pitch_rad = 0.0;       ///< arms horizontal
  double lift_pitch_rad = -0.35;      ///< hands about 0.2 m higher
  double reach_s = 1.5;
  double close_s = 1.0;
  double grip_check_s = 0.3;          ///< dwell before the grip is checked
  double lift_s = 1.5;
  double grip_error_rad = 0.02;
  double clap_period_s = 0.8;
  int clap_count = 3;
  double disco_period_s = 1.2;
  int disco_count = 3;

  /// Throws std::invalid_argument naming the first bad field.
  void validate() const;
};

struct ArmCounters {
  uint64_t actions_started = 0;
  uint64_t actions_rejected = 0;  ///< e.g. clap while holding the box, release while idle
  uint64_t grasps_succeeded = 0;
  uint64_t grasps_failed = 0;
  uint64_t grasps_aborted = 0;  ///< a release during the reach or the close: the hands open, return
};

class ArmSequencer {
 public:
  explicit ArmSequencer(const ArmMotionConfig& config);

  /// Starts `action` at now_us from the measured pose. Returns false (and counts) when the action
  /// does not apply in the current phase (grasp/clap/disco need idle or failed-and-returned; release
  /// needs a grasp: lifting or holding lowers, opens and returns; moving or closing aborts the grasp,
  /// opening the hands where they are and returning, so that a controller that called the grasp off
  /// is never left with a box in the hands it does not know of).
  bool start(ArmAction action, int64_t now_us, const std::array<ArmAngles, 2>& measured);

  /// Servo targets at now_us; checks the grip against the measured pose.
  std::array<ArmAngles, 2> update(int64_t now_us, const std::array<ArmAngles, 2>& measured);

  ArmPhase phase() const { return phase_; }
  bool box_grasped() const { return grasped_; }
  const ArmCounters& counters() const { return counters_; }
  const ArmMotionConfig& config() const { return config_; }

 private:
  struct Segment {
    std::array<ArmAngles, 2> target{};
    int64_t duration_us = 0;
    ArmPhase phase = ArmPhase::idle;
  };
  static constexpr size_t kMaxSegments = 32;

  void clear(int64_t now_us);
  void append(ArmPhase phase, const std::array<ArmAngles, 2>& target, double duration_s);
  void append_return_to_idle(ArmPhase phase);
  bool grip_sensed(const std::array<ArmAngles, 2>& measured) const;

  ArmMotionConfig config_;
  ArmPhase phase_ = ArmPhase::idle;
  bool grasped_ = false;
  bool initialised_ = false;
  ArmCounters counters_{};
  std::array<Segment, kMaxSegments> segments_{};
  size_t segment_count_ = 0;
  size_t current_ = 0;
  int64_t segment_start_us_ = 0;
  std::array<ArmAngles, 2> segment_from_{};
  std::array<ArmAngles, 2> last_target_{};
};

/// Minimum-jerk blend s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 for tau in [0, 1] (clamped).
double minimum_jerk(double tau);

}  // namespace fogbot::sim
