#pragma once
// When a straight reverse (the grasp retry's back-off, the search's reverse) has gone far enough.
#include <cstdint>

#include "server/ibvs/geometry.hpp"

namespace fogbot::server::ibvs {

/// A reverse begun at pose `from` at since_us has covered distance_m by odometry (the robot is now at
/// `pose`), or has run out of time: at speed_mps it needs distance_m / speed_mps, so it is bounded by
/// twice that plus round_trip_us (the command's way out and the odometry's way back) plus slack_us, in
/// case odometry stops arriving. Requires speed_mps > 0.
bool reversed_enough(const RobotPose& from, int64_t since_us, const RobotPose& pose, int64_t now_us,
                     double distance_m, double speed_mps, int64_t round_trip_us, int64_t slack_us);

}  // namespace fogbot::server::ibvs
