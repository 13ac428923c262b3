#include "server/ibvs/reverse_by_odometry.hpp"

namespace fogbot::server::ibvs {

bool reversed_enough(const RobotPose& from, int64_t since_us, const RobotPose& pose, int64_t now_us,
                     double distance_m, double speed_mps, int64_t round_trip_us, int64_t slack_us) {
  const double reversed_m = -motion_between(from, pose).forward_m;
  const int64_t limit_us = static_cast<int64_t>(2e6 * distance_m / speed_mps) + round_trip_us + slack_us;
  return reversed_m >= distance_m || now_us - since_us >= limit_us;
}

}  // namespace fogbot::server::ibvs
