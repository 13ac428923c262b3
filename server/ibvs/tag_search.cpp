#include "server/ibvs/tag_search.hpp"

#include <algorithm>
#include <cmath>

#include "server/ibvs/reverse_by_odometry.hpp"

namespace fogbot::server::ibvs {
namespace {

constexpr double kFullTurnRad = 2 * 3.14159265358979323846;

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
  if (std::holds_alternative<Reversing>(state_) || std::holds_alternative<Sweeping>(state_)) {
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

PickupCommand TagSearch::step(int64_t now_us, const RobotPose& pose, int64_t round_trip_us) {
  if (auto* scan = std::get_if<Scanning>(&state_)) return scan_step(*scan, now_us, pose, round_trip_us);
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
}

}  // namespace fogbot::server::ibvs
