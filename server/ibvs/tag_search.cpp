#include "server/ibvs/tag_search.hpp"

#include <algorithm>
#include <cmath>

#include "server/ibvs/reverse_by_odometry.hpp"

namespace fogbot::server::ibvs {
namespace {

constexpr double kFullTurnRad = 2 * 3.14159265358979323846;
constexpr double kHalfTurnRad = 0.5 * kFullTurnRad;
// The return's turns and heading hold: yaw rate = kTurnGainPerS x heading error, clamped to the search
// rate. 1.5 per second at 5 Hz is 0.3 per period, stable with up to 3 periods of delay (docs/ibvs.md,
// "Delay": K < 0.445 at d = 3).
constexpr double kTurnGainPerS = 1.5;
// The drives slow to the distance left per second near the goal, but not below this.
constexpr double kMinDriveSpeedMps = 0.1;
// Nearer than this to the goal a drive holds its heading: the bearing to a point under the robot
// swings.
constexpr double kHoldHeadingWithinM = 0.3;
// Within this of the viewpoint the robot already stands there: no return.
constexpr double kAtViewpointM = 0.2;

double clamp_abs(double value, double limit) { return std::clamp(value, -limit, limit); }

// A leg to (x_m, y_m) is driven backwards when the point lies behind the robot and at most
// max_backwards_m away (the search's own reverse): less turning, and the camera keeps looking the
// way it looked.
bool drive_backwards(const RobotPose& pose, double x_m, double y_m, double max_backwards_m) {
  const double bearing_rad = std::atan2(y_m - pose.y_m, x_m - pose.x_m);
  return std::cos(bearing_rad - pose.heading_rad) < 0 &&
         std::hypot(x_m - pose.x_m, y_m - pose.y_m) <= max_backwards_m;
}

}  // namespace

TagSearch::TagSearch(const PickupConfig& config, const CameraModel& camera)
    : config_(config), camera_(camera) {}

void TagSearch::wait() { state_ = Waiting{}; }

void TagSearch::blind() { state_ = Blind{}; }

void TagSearch::scan(int64_t now_us, const RobotPose& pose, int64_t first_scan_us) {
  if (config_.search_timeout_us <= 0) {
    state_ = Waiting{};
    return;
  }
  state_ = Scanning{std::min(first_scan_us, now_us), ScanStage::turn, now_us, pose, 0, pose.heading_rad};
}

void TagSearch::begin(int64_t now_us, const SearchClue& clue, bool after_occlusion,
                      const RobotPose& pose) {
  // Where the tag went: the tracker's prediction for a moving tag, else the last estimate the law used
  // (which includes the prediction).
  const double half = 0.5 * clue.size_px;
  const bool known = clue.size_px > 0 && std::isfinite(clue.size_px) && std::isfinite(clue.centre_x_px);
  const double offset_px = clue.centre_x_px - config_.target_x_px;
  double first_side = clue.predicted_side;
  bool side_known = clue.predicted_side != 0;
  bool reverse = false;
  if (after_occlusion) {
    // Over half the target size: the view is narrow enough that reversing may show the tag.
    reverse = known && clue.size_px > 0.5 * config_.target_size_px;
    if (!side_known && known && std::abs(offset_px) > config_.tolerance_x_px) {
      first_side = offset_px < 0 ? 1.0 : -1.0;
      side_known = true;
    }
  } else {
    const bool out_left = known && clue.centre_x_px - half < config_.edge_margin_px;
    const bool out_right = known && clue.centre_x_px + half > camera_.width_px - 1 - config_.edge_margin_px;
    reverse = known && clue.size_px > config_.search_too_close_factor * config_.target_size_px;
    if (!side_known && out_left != out_right) {
      first_side = out_left ? 1.0 : -1.0;
      side_known = true;
    }
  }
  if (first_side == 0) first_side = 1.0;
  const bool enabled = config_.search_timeout_us > 0;
  // Vanished mid-image and not predicted elsewhere (an occlusion): wait in place first, then search.
  const bool occluded = !after_occlusion && !side_known && !reverse;
  if (!enabled) {
    state_ = Waiting{};
  } else if (occluded) {
    state_ = OcclusionWait{now_us};
  } else if (reverse && !side_known) {
    // Reversing first when the side is not known: the wider view may show the tag without a turn.
    state_ = Reversing{Search{now_us, first_side}, pose};
  } else {
    state_ = Sweeping{Search{now_us, first_side},
                      reverse ? std::optional<RobotPose>(pose) : std::nullopt, Leg::toward_first_side,
                      now_us, pose.heading_rad};
  }
}

bool TagSearch::occlusion_wait_over(int64_t now_us) const {
  const auto* wait = std::get_if<OcclusionWait>(&state_);
  return wait != nullptr && now_us - wait->since_us > config_.occlusion_wait_us;
}

Reason TagSearch::reason() const {
  if (std::holds_alternative<Blind>(state_)) return Reason::no_frames;
  if (std::holds_alternative<Reversing>(state_) || std::holds_alternative<Sweeping>(state_) ||
      std::holds_alternative<Returning>(state_)) {
    return Reason::searching;
  }
  if (std::holds_alternative<Scanning>(state_)) return Reason::scanning;
  if (std::holds_alternative<NotFound>(state_)) return Reason::tag_not_found;
  return Reason::lost_waiting;
}

PickupCommand TagSearch::scan_step(Scanning& scan, int64_t now_us, const RobotPose& pose, int64_t round_trip_us) {
  PickupCommand command;
  const double rate = std::min(config_.search_yaw_rate_radps, config_.max_yaw_rate_radps);
  scan.turned_rad += std::abs(wrap_angle(pose.heading_rad - scan.last_heading_rad));
  scan.last_heading_rad = pose.heading_rad;
  const int64_t turn_limit_us = static_cast<int64_t>(2e6 * kFullTurnRad / rate) + round_trip_us;
  const int64_t reverse_limit_us =
      static_cast<int64_t>(2e6 * config_.search_reverse_m / config_.search_reverse_speed_mps) + round_trip_us;
  if (now_us - scan.since_us >= 2 * turn_limit_us + reverse_limit_us) {
    // The whole scan's bound, which restarts after blindness do not extend.
    state_ = NotFound{scan.since_us};
    return command;
  }
  const auto next = [&](ScanStage stage) {
    scan.stage = stage;
    scan.stage_since_us = now_us;
    scan.from = pose;
    scan.turned_rad = 0;
  };
  if (scan.stage == ScanStage::turn &&
      (scan.turned_rad >= kFullTurnRad || now_us - scan.stage_since_us >= turn_limit_us)) {
    next(ScanStage::reverse);
  }
  if (scan.stage == ScanStage::reverse &&
      reversed_enough(scan.from, scan.stage_since_us, pose, now_us, config_.search_reverse_m,
                      config_.search_reverse_speed_mps, round_trip_us, 0)) {
    next(ScanStage::turn_again);
  }
  if (scan.stage == ScanStage::turn_again &&
      (scan.turned_rad >= kFullTurnRad || now_us - scan.stage_since_us >= turn_limit_us)) {
    state_ = NotFound{scan.since_us};
    return command;
  }
  if (scan.stage == ScanStage::reverse) {
    command.linear_mps = static_cast<float>(-std::min(config_.search_reverse_speed_mps, config_.max_linear_mps));
  } else {
    command.yaw_rate_radps = static_cast<float>(rate);  // left, as a search with no side known
  }
  return command;
}

std::optional<TagSearch::Returning> TagSearch::plan_return(int64_t now_us, const Search& search,
                                                          const RobotPose& pose, const TagPlace& place) const {
  if (config_.search_return_timeout_us <= 0) return std::nullopt;
  const double nx = std::cos(place.normal_rad);
  const double ny = std::sin(place.normal_rad);
  Returning ret;
  ret.search = search;
  ret.since_us = now_us;
  ret.stage_since_us = now_us;
  ret.from = pose;
  ret.view_x_m = place.x_m + config_.search_return_standoff_m * nx;
  ret.view_y_m = place.y_m + config_.search_return_standoff_m * ny;
  ret.face_rad = wrap_angle(place.normal_rad + kHalfTurnRad);
  // In the near field, back off first: along the normal when in front of the tag's plane (out to
  // search_near_field_m along it), else straight out from the tag (beside or behind its box).
  const double dx = pose.x_m - place.x_m;
  const double dy = pose.y_m - place.y_m;
  const double tag_m = std::hypot(dx, dy);
  double length_m = 0;
  double leg_from_x = pose.x_m;
  double leg_from_y = pose.y_m;
  if (tag_m < config_.search_near_field_m) {
    const double along_m = dx * nx + dy * ny;
    double ux = nx;
    double uy = ny;
    double back_m = config_.search_near_field_m - along_m;
    if (along_m < 0 && tag_m > 1e-6) {
      ux = dx / tag_m;
      uy = dy / tag_m;
      back_m = config_.search_near_field_m - tag_m;
    }
    ret.goal_x_m = pose.x_m + back_m * ux;
    ret.goal_y_m = pose.y_m + back_m * uy;
    ret.backwards = std::cos(pose.heading_rad - std::atan2(uy, ux)) < 0;  // whatever its length (< 0.6 m)
    ret.stage = ReturnStage::align_back_off;
    length_m += back_m;
    leg_from_x = ret.goal_x_m;
    leg_from_y = ret.goal_y_m;
  }
  const double view_m = std::hypot(ret.view_x_m - leg_from_x, ret.view_y_m - leg_from_y);
  length_m += view_m;
  if (length_m > config_.search_return_max_m) return std::nullopt;
  if (ret.stage != ReturnStage::align_back_off) {
    if (view_m < kAtViewpointM) return std::nullopt;  // already there: the sweep goes on round
    ret.stage = ReturnStage::turn_to_point;
    ret.backwards = drive_backwards(pose, ret.view_x_m, ret.view_y_m, config_.search_reverse_m);
  }
  return ret;
}

PickupCommand TagSearch::return_step(Returning& ret, int64_t now_us, const RobotPose& pose,
                                     int64_t round_trip_us) {
  PickupCommand command;
  const auto to_scan = [&]() {
    // Where the tag was known to be, facing it, and still nothing (the box moved, or odometry
    // drifted): the full scan, which ends the pickup if it finds nothing either.
    scan(now_us, pose, now_us);
    return scan_step(std::get<Scanning>(state_), now_us, pose, round_trip_us);
  };
  if (now_us - ret.since_us > config_.search_return_timeout_us) return to_scan();
  const double rate = std::min(config_.search_yaw_rate_radps, config_.max_yaw_rate_radps);
  const double speed = std::min(config_.search_return_speed_mps, config_.max_linear_mps);
  const int64_t turn_limit_us = static_cast<int64_t>(2e6 * kHalfTurnRad / rate) + round_trip_us;
  const auto next = [&](ReturnStage stage) {
    ret.stage = stage;
    ret.stage_since_us = now_us;
    ret.from = pose;
  };
  const auto bearing_to = [&](double x_m, double y_m) { return std::atan2(y_m - pose.y_m, x_m - pose.x_m); };
  // At most one pass through every stage per step: a stage that is done hands over to the next at
  // once, so the step's command is the next stage's.
  for (int pass = 0; pass < 5; ++pass) {
    const bool back_off = ret.stage == ReturnStage::align_back_off || ret.stage == ReturnStage::back_off;
    const double goal_x = back_off ? ret.goal_x_m : ret.view_x_m;
    const double goal_y = back_off ? ret.goal_y_m : ret.view_y_m;
    const bool backwards = ret.backwards;
    if (ret.stage == ReturnStage::align_back_off || ret.stage == ReturnStage::turn_to_point ||
        ret.stage == ReturnStage::face_tag) {
      double want_rad = ret.face_rad;
      if (ret.stage != ReturnStage::face_tag) {
        want_rad = bearing_to(goal_x, goal_y) + (backwards ? kHalfTurnRad : 0.0);
      }
      const double error_rad = wrap_angle(want_rad - pose.heading_rad);
      if (std::abs(error_rad) > kHeadingToleranceRad && now_us - ret.stage_since_us < turn_limit_us) {
        command.yaw_rate_radps = static_cast<float>(clamp_abs(kTurnGainPerS * error_rad, rate));
        return command;
      }
      if (ret.stage == ReturnStage::face_tag) return to_scan();
      next(ret.stage == ReturnStage::align_back_off ? ReturnStage::back_off : ReturnStage::drive);
      continue;
    }
    // A drive (back_off or drive): straight to the goal by odometry, forward or backward.
    const double sign = backwards ? -1.0 : 1.0;
    const double leg_m = std::hypot(goal_x - ret.from.x_m, goal_y - ret.from.y_m);
    const double left_m = sign * ((goal_x - pose.x_m) * std::cos(pose.heading_rad) +
                                  (goal_y - pose.y_m) * std::sin(pose.heading_rad));
    const double driven_m = std::hypot(pose.x_m - ret.from.x_m, pose.y_m - ret.from.y_m);
    const int64_t drive_limit_us = static_cast<int64_t>(2e6 * leg_m / speed) + round_trip_us;
    if (left_m > kArrivedM && driven_m < leg_m + kDriveSlackM && now_us - ret.stage_since_us < drive_limit_us) {
      command.linear_mps = static_cast<float>(sign * std::min(speed, std::max(kMinDriveSpeedMps, left_m)));
      if (std::hypot(goal_x - pose.x_m, goal_y - pose.y_m) > kHoldHeadingWithinM) {
        const double want_rad = bearing_to(goal_x, goal_y) + (backwards ? kHalfTurnRad : 0.0);
        command.yaw_rate_radps =
            static_cast<float>(clamp_abs(kTurnGainPerS * wrap_angle(want_rad - pose.heading_rad), rate));
      }
      return command;
    }
    if (ret.stage == ReturnStage::back_off) {
      const bool there = std::hypot(ret.view_x_m - pose.x_m, ret.view_y_m - pose.y_m) < kAtViewpointM;
      next(there ? ReturnStage::face_tag : ReturnStage::turn_to_point);
      ret.backwards = drive_backwards(pose, ret.view_x_m, ret.view_y_m, config_.search_reverse_m);
    } else {
      next(ReturnStage::face_tag);
    }
  }
  return command;
}

PickupCommand TagSearch::step(int64_t now_us, const RobotPose& pose, int64_t round_trip_us,
                              const std::optional<TagPlace>& place) {
  if (auto* scan = std::get_if<Scanning>(&state_)) return scan_step(*scan, now_us, pose, round_trip_us);
  if (auto* ret = std::get_if<Returning>(&state_)) return return_step(*ret, now_us, pose, round_trip_us);
  PickupCommand command;
  const float reverse_mps =
      static_cast<float>(-std::min(config_.search_reverse_speed_mps, config_.max_linear_mps));
  const auto reversed = [&](const RobotPose& from, int64_t since_us) {
    return reversed_enough(from, since_us, pose, now_us, config_.search_reverse_m,
                           config_.search_reverse_speed_mps, round_trip_us, 0);
  };
  if (const auto* reversing = std::get_if<Reversing>(&state_)) {
    const Search search = reversing->search;
    if (now_us - search.since_us > config_.search_timeout_us) {
      // The search where the tag went found nothing: the full scan (a turn, a reverse, a turn) next,
      // which ends the pickup with its reason if it finds nothing either; never a silent wait.
      scan(now_us, pose, now_us);
      return scan_step(std::get<Scanning>(state_), now_us, pose, round_trip_us);
    }
    if (!reversed(reversing->from, search.since_us)) {
      command.linear_mps = reverse_mps;
      return command;
    }
    state_ = Sweeping{search, std::nullopt, Leg::toward_first_side, now_us, pose.heading_rad};
  } else if (auto* sweeping = std::get_if<Sweeping>(&state_)) {
    if (now_us - sweeping->search.since_us > config_.search_timeout_us) {
      scan(now_us, pose, now_us);  // as above
      return scan_step(std::get<Scanning>(state_), now_us, pose, round_trip_us);
    }
    if (sweeping->reversing_from) {
      if (reversed(*sweeping->reversing_from, sweeping->search.since_us)) {
        sweeping->reversing_from.reset();
      } else {
        command.linear_mps = reverse_mps;
      }
    }
  } else {
    return command;  // waiting, blind or not found
  }
  // The sweep, by odometry heading; each leg is bounded in time too (twice its nominal time plus the
  // round trip) in case odometry does not arrive.
  Sweeping& sweep = std::get<Sweeping>(state_);
  const double first_side = sweep.search.first_side;
  const double rate = std::min(config_.search_yaw_rate_radps, config_.max_yaw_rate_radps);
  const double turned = first_side * wrap_angle(pose.heading_rad - sweep.start_heading_rad);
  const auto limit_us = [&](double angle) {
    return static_cast<int64_t>(2e6 * angle / rate) + round_trip_us;
  };
  if (sweep.leg == Leg::toward_first_side &&
      (turned >= config_.search_sweep_rad ||
       now_us - sweep.leg_since_us >= limit_us(config_.search_sweep_rad))) {
    sweep.leg = Leg::back_across;
    sweep.leg_since_us = now_us;
  } else if (sweep.leg == Leg::back_across &&
             (-turned >= config_.search_sweep_rad ||
              now_us - sweep.leg_since_us >= limit_us(2 * config_.search_sweep_rad))) {
    sweep.leg = Leg::round;
    sweep.leg_since_us = now_us;
    // Both ways turned and nothing: rather than on round where it stands (a turning search cannot
    // see a tag from behind, nor one nearer than the near field), back in front of where it was.
    if (place && !place->moving) {
      if (std::optional<Returning> ret = plan_return(now_us, sweep.search, pose, *place)) {
        state_ = *ret;
        return return_step(std::get<Returning>(state_), now_us, pose, round_trip_us);
      }
    }
  }
  const double sign = sweep.leg == Leg::toward_first_side ? first_side : -first_side;
  command.yaw_rate_radps = static_cast<float>(sign * rate);
  return command;
}

void shift_times(TagSearch::State& state, int64_t delta_us) {
  if (auto* wait = std::get_if<TagSearch::OcclusionWait>(&state)) wait->since_us += delta_us;
  if (auto* reversing = std::get_if<TagSearch::Reversing>(&state)) reversing->search.since_us += delta_us;
  if (auto* sweeping = std::get_if<TagSearch::Sweeping>(&state)) {
    sweeping->search.since_us += delta_us;
    sweeping->leg_since_us += delta_us;
  }
  if (auto* scanning = std::get_if<TagSearch::Scanning>(&state)) {
    scanning->since_us += delta_us;
    scanning->stage_since_us += delta_us;
  }
  if (auto* not_found = std::get_if<TagSearch::NotFound>(&state)) not_found->since_us += delta_us;
  if (auto* ret = std::get_if<TagSearch::Returning>(&state)) {
    ret->search.since_us += delta_us;
    ret->since_us += delta_us;
    ret->stage_since_us += delta_us;
  }
}

}  // namespace fogbot::server::ibvs
