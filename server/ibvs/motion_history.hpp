#pragma once
// A bounded history of the robot's reported odometry, to look up where the robot was when a frame was
// captured and how it moved since then.
#include <array>
#include <cstddef>
#include <cstdint>

#include "server/ibvs/geometry.hpp"

namespace fogbot::server::ibvs {

/// How a pose lookup was answered.
enum class PoseLookup : uint8_t {
  interpolated,  // t lies inside the history
  clamped_old,   // t is before the oldest sample: the oldest pose is returned
  clamped_new,   // t is after the newest sample: the newest pose is returned (no extrapolation)
  empty,         // no sample yet: the origin is returned
};

class MotionHistory {
 public:
  static constexpr size_t capacity = 128;  // 6.4 s of 20 Hz telemetry

  enum class AddResult : uint8_t { added, out_of_order, not_finite };

  /// The samples, oldest first, as plain data: what a checkpoint carries (docs/fleet.md, "The pickup
  /// checkpoint").
  struct State {
    std::array<RobotMotion, capacity> samples{};
    size_t count = 0;
  };

  /// Appends a sample; samples must come in strictly increasing time.
  AddResult add(const RobotMotion& motion);
  void clear();

  size_t size() const { return count_; }
  bool empty() const { return count_ == 0; }
  /// Newest sample; requires !empty().
  const RobotMotion& newest() const;
  /// Pose at t_us, linearly interpolated (heading through the shortest arc).
  PoseLookup pose_at(int64_t t_us, RobotPose& pose) const;
  /// Newest pose (origin when empty).
  RobotPose newest_pose() const;
  /// Forward speed from the two newest samples (0 with fewer than two).
  double newest_forward_speed_mps() const;

  /// A snapshot of the samples.
  State state() const;
  /// Continues from a snapshot: the samples are added in order as add() would take them (a sample
  /// add() refuses is left out; at most capacity are read).
  void restore(const State& state);

 private:
  const RobotMotion& at(size_t i) const;  // 0 = oldest

  std::array<RobotMotion, capacity> ring_{};
  size_t head_ = 0;  // index of the oldest
  size_t count_ = 0;
};

RobotPose pose_of(const RobotMotion& motion);

/// Moves the samples' times by delta_us (a snapshot taken on another clock). Their only time field is
/// time_us. Requires times and delta small enough not to overflow (a checkpoint bounds both).
void shift_times(MotionHistory::State& state, int64_t delta_us);

}  // namespace fogbot::server::ibvs
