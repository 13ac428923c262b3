#include "server/ibvs/motion_history.hpp"

#include <cassert>
#include <cmath>

namespace fogbot::server::ibvs {

RobotPose pose_of(const RobotMotion& motion) {
  return RobotPose{motion.odom_x_m, motion.odom_y_m, motion.odom_heading_rad, motion.height_m};
}

MotionHistory::AddResult MotionHistory::add(const RobotMotion& motion) {
  if (!std::isfinite(motion.odom_x_m) || !std::isfinite(motion.odom_y_m) ||
      !std::isfinite(motion.odom_heading_rad) || !std::isfinite(motion.height_m)) {
    return AddResult::not_finite;
  }
  if (count_ > 0 && motion.time_us <= newest().time_us) return AddResult::out_of_order;
  if (count_ < capacity) {
    ring_[(head_ + count_) % capacity] = motion;
    ++count_;
  } else {
    ring_[head_] = motion;
    head_ = (head_ + 1) % capacity;
  }
  return AddResult::added;
}

void MotionHistory::clear() {
  head_ = 0;
  count_ = 0;
}

const RobotMotion& MotionHistory::at(size_t i) const {
  assert(i < count_);
  return ring_[(head_ + i) % capacity];
}

const RobotMotion& MotionHistory::newest() const {
  assert(count_ > 0);
  return at(count_ - 1);
}

RobotPose MotionHistory::newest_pose() const { return empty() ? RobotPose{} : pose_of(newest()); }

PoseLookup MotionHistory::pose_at(int64_t t_us, RobotPose& pose) const {
  if (count_ == 0) {
    pose = RobotPose{};
    return PoseLookup::empty;
  }
  if (t_us <= at(0).time_us) {
    pose = pose_of(at(0));
    return t_us == at(0).time_us ? PoseLookup::interpolated : PoseLookup::clamped_old;
  }
  if (t_us >= newest().time_us) {
    pose = pose_of(newest());
    return t_us == newest().time_us ? PoseLookup::interpolated : PoseLookup::clamped_new;
  }
  // Binary search for the first sample later than t_us.
  size_t lo = 0;
  size_t hi = count_ - 1;
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (at(mid).time_us <= t_us) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const RobotMotion& a = at(lo);
  const RobotMotion& b = at(hi);
  const double f = static_cast<double>(t_us - a.time_us) / static_cast<double>(b.time_us - a.time_us);
  pose.x_m = a.odom_x_m + f * (b.odom_x_m - a.odom_x_m);
  pose.y_m = a.odom_y_m + f * (b.odom_y_m - a.odom_y_m);
  pose.heading_rad =
      wrap_angle(a.odom_heading_rad + f * wrap_angle(b.odom_heading_rad - a.odom_heading_rad));
  pose.height_m = a.height_m + f * (b.height_m - a.height_m);
  return PoseLookup::interpolated;
}

MotionHistory::State MotionHistory::state() const {
  State state;
  for (size_t i = 0; i < count_; ++i) state.samples[i] = at(i);
  state.count = count_;
  return state;
}

void MotionHistory::restore(const State& state) {
  clear();
  for (size_t i = 0; i < state.count && i < capacity; ++i) add(state.samples[i]);
}

void shift_times(MotionHistory::State& state, int64_t delta_us) {
  for (size_t i = 0; i < state.count && i < MotionHistory::capacity; ++i) state.samples[i].time_us += delta_us;
}

double MotionHistory::newest_forward_speed_mps() const {
  if (count_ < 2) return 0;
  const RobotMotion& a = at(count_ - 2);
  const RobotMotion& b = at(count_ - 1);
  const MotionDelta d = motion_between(pose_of(a), pose_of(b));
  return d.forward_m / (static_cast<double>(b.time_us - a.time_us) * 1e-6);
}

}  // namespace fogbot::server::ibvs
