#pragma once
// The path a simulated robot drove before its grasp, and the time a robot at the edge's speed limits
// would need for that same path: the yardstick of a pickup's time (docs/scenario.md, "Time against
// the limit"). Fed the simulator's true pose after each step; it samples the pose every
// sample_period_us (so the balancer's millimetre sway is not counted as path) and adds, for each
// sampled segment, the longer of its length over the linear limit and its turn over the yaw limit:
// the time the segment takes when whichever axis binds runs at its limit. Acceleration is not
// counted, so the figure is a lower bound of what any robot with these limits needs. Pure.
#include <cstdint>
#include <optional>

namespace fogbot::edge {

struct SpeedLimits {
  double linear_mps = 0.6;   ///< the edge's linear.max_abs
  double yaw_radps = 1.5;    ///< the edge's yaw.max_abs
  /// Throws std::invalid_argument unless both are finite and > 0.
  void validate() const;
};

class PathAtLimit {
 public:
  /// Throws std::invalid_argument for bad limits or a period <= 0.
  explicit PathAtLimit(const SpeedLimits& limits, std::int64_t sample_period_us = 100'000);

  /// The pose at now_us (world frame, metres and radians; yaw unwrapped or not). The first call sets
  /// the start; later ones count once at least a sample period has passed since the last sample.
  void on_pose(std::int64_t now_us, double x_m, double y_m, double yaw_rad);
  /// Ends the path at the last pose given: later poses are ignored.
  void close() { closed_ = true; }

  [[nodiscard]] bool closed() const { return closed_; }
  [[nodiscard]] double length_m() const { return length_m_; }
  [[nodiscard]] double rotation_rad() const { return rotation_rad_; }
  /// The time the sampled path takes at the limits.
  [[nodiscard]] double at_limit_s() const { return at_limit_s_; }

 private:
  SpeedLimits limits_;
  std::int64_t sample_period_us_;
  struct Pose {
    std::int64_t t_us;
    double x_m, y_m, yaw_rad;
  };
  std::optional<Pose> last_;
  bool closed_ = false;
  double length_m_ = 0;
  double rotation_rad_ = 0;
  double at_limit_s_ = 0;
};

}  // namespace fogbot::edge
