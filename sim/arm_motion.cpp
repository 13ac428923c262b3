#include "sim/arm_motion.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace fogbot::sim {
namespace {

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("ArmMotionConfig: " + message);
}

std::array<ArmAngles, 2> both(double pitch_rad, double yaw_rad) {
  return {ArmAngles{pitch_rad, yaw_rad}, ArmAngles{pitch_rad, yaw_rad}};
}

int64_t to_us(double seconds) { return static_cast<int64_t>(std::llround(seconds * 1e6)); }

}  // namespace

double minimum_jerk(double tau) {
  const double t = std::clamp(tau, 0.0, 1.0);
  return t * t * t * (10.0 - 15.0 * t + 6.0 * t * t);
}

void ArmMotionConfig::validate() const {
  const auto finite = [](double v) { return std::isfinite(v); };
  require(finite(idle.pitch_rad) && finite(idle.yaw_rad), "idle pose must be finite");
  require(finite(open_yaw_rad) && finite(closed_yaw_rad) && closed_yaw_rad < open_yaw_rad,
          "closed_yaw_rad must be below open_yaw_rad");
  require(finite(reach_pitch_rad) && finite(lift_pitch_rad), "pitches must be finite");
  for (const double d : {reach_s, close_s, lift_s, clap_period_s, disco_period_s}) {
    require(finite(d) && d > 0.0 && d <= 30.0, "durations must be in (0, 30] s");
  }
  require(finite(grip_check_s) && grip_check_s >= 0.0 && grip_check_s <= 5.0,
          "grip_check_s must be in [0, 5]");
  require(finite(grip_error_rad) && grip_error_rad > 0.0 &&
              grip_error_rad < (open_yaw_rad - closed_yaw_rad),
          "grip_error_rad must be positive and below the closing travel");
  require(clap_count >= 1 && clap_count <= 10, "clap_count must be in [1, 10]");
  require(disco_count >= 1 && disco_count <= 10, "disco_count must be in [1, 10]");
}

ArmSequencer::ArmSequencer(const ArmMotionConfig& config) : config_(config) {
  config_.validate();
  last_target_ = {config_.idle, config_.idle};
}

void ArmSequencer::clear(int64_t now_us) {
  segment_count_ = 0;
  current_ = 0;
  segment_start_us_ = now_us;
  segment_from_ = last_target_;
}

void ArmSequencer::append(ArmPhase phase, const std::array<ArmAngles, 2>& target,
                          double duration_s) {
  assert(segment_count_ < kMaxSegments);
  segments_[segment_count_++] = Segment{target, to_us(duration_s), phase};
}

void ArmSequencer::append_return_to_idle(ArmPhase phase) {
  append(phase, {config_.idle, config_.idle}, config_.reach_s);
}

bool ArmSequencer::grip_sensed(const std::array<ArmAngles, 2>& measured) const {
  // Both hands must be held outside their closed target by the box.
  for (const ArmAngles& arm : measured) {
    if (arm.yaw_rad - config_.closed_yaw_rad < config_.grip_error_rad) return false;
  }
  return true;
}

bool ArmSequencer::start(ArmAction action, int64_t now_us,
                         const std::array<ArmAngles, 2>& measured) {
  if (!initialised_) {
    last_target_ = measured;
    initialised_ = true;
  }
  const bool at_rest = phase_ == ArmPhase::idle;
  const bool carrying = phase_ == ArmPhase::holding || phase_ == ArmPhase::lifting;
  switch (action) {
    case ArmAction::none:
      return false;
    case ArmAction::grasp: {
      if (!at_rest) break;
      clear(now_us);
      const double reach = config_.reach_pitch_rad;
      append(ArmPhase::moving, both(reach, config_.open_yaw_rad), config_.reach_s);
      append(ArmPhase::closing, both(reach, config_.closed_yaw_rad), config_.close_s);
      append(ArmPhase::closing, both(reach, config_.closed_yaw_rad), config_.grip_check_s);
      append(ArmPhase::lifting, both(config_.lift_pitch_rad, config_.closed_yaw_rad),
             config_.lift_s);
      append(ArmPhase::holding, both(config_.lift_pitch_rad, config_.closed_yaw_rad), 1.0);
      phase_ = ArmPhase::moving;
      ++counters_.actions_started;
      return true;
    }
    case ArmAction::release: {
      const bool grasping = phase_ == ArmPhase::moving || phase_ == ArmPhase::closing;
      if (!carrying && !grasping) break;
      clear(now_us);
      const double reach = config_.reach_pitch_rad;
      if (carrying) {
        append(ArmPhase::releasing, both(reach, config_.closed_yaw_rad), config_.lift_s);  // lower
      } else {
        ++counters_.grasps_aborted;
      }
      append(ArmPhase::releasing, both(reach, config_.open_yaw_rad), config_.close_s);
      append_return_to_idle(ArmPhase::releasing);
      phase_ = ArmPhase::releasing;
      grasped_ = false;
      ++counters_.actions_started;
      return true;
    }
    case ArmAction::clap: {
      if (!at_rest) break;
      clear(now_us);
      const double half = config_.clap_period_s / 2.0;
      append(ArmPhase::preset, both(config_.reach_pitch_rad, 0.25), config_.reach_s);
      for (int i = 0; i < config_.clap_count; ++i) {
        append(ArmPhase::preset, both(config_.reach_pitch_rad, -0.30), half);
        append(ArmPhase::preset, both(config_.reach_pitch_rad, 0.25), half);
      }
      append_return_to_idle(ArmPhase::preset);
      phase_ = ArmPhase::preset;
      ++counters_.actions_started;
      return true;
    }
    case ArmAction::disco: {
      if (!at_rest) break;
      clear(now_us);
      const double half = config_.disco_period_s / 2.0;
      const ArmAngles up{-1.3, 0.3};
      const ArmAngles down{0.4, 0.3};
      for (int i = 0; i < config_.disco_count; ++i) {
        append(ArmPhase::preset, {up, down}, half);
        append(ArmPhase::preset, {down, up}, half);
      }
      append_return_to_idle(ArmPhase::preset);
      phase_ = ArmPhase::preset;
      ++counters_.actions_started;
      return true;
    }
  }
  ++counters_.actions_rejected;
  return false;
}

std::array<ArmAngles, 2> ArmSequencer::update(int64_t now_us,
                                              const std::array<ArmAngles, 2>& measured) {
  if (!initialised_) {
    // Start from the idle pose: the arms move there from wherever they were built.
    segment_from_ = measured;
    last_target_ = measured;
    initialised_ = true;
    clear(now_us);
    append_return_to_idle(ArmPhase::idle);
  }
  // Walk through finished segments; a segment's end may trigger a grip decision.
  while (current_ < segment_count_ &&
         now_us - segment_start_us_ >= segments_[current_].duration_us) {
    const Segment& done = segments_[current_];
    segment_start_us_ += done.duration_us;
    segment_from_ = done.target;
    ++current_;
    const bool next_is_lift = current_ < segment_count_ &&
                              segments_[current_].phase == ArmPhase::lifting &&
                              done.phase == ArmPhase::closing;
    if (next_is_lift) {
      if (grip_sensed(measured)) {
        grasped_ = true;
      } else {
        ++counters_.grasps_failed;
        clear(now_us);
        append(ArmPhase::failed, both(config_.reach_pitch_rad, config_.open_yaw_rad),
               config_.close_s);
        append_return_to_idle(ArmPhase::failed);
        phase_ = ArmPhase::failed;
        break;
      }
    }
    if (done.phase == ArmPhase::lifting && grasped_) ++counters_.grasps_succeeded;
  }
  if (current_ >= segment_count_) {
    // Sequence over: holding stays holding, everything else rests at idle.
    if (phase_ != ArmPhase::holding && phase_ != ArmPhase::lifting) {
      phase_ = ArmPhase::idle;
    } else {
      phase_ = ArmPhase::holding;
    }
    if (segment_count_ > 0) last_target_ = segments_[segment_count_ - 1].target;
  } else {
    const Segment& segment = segments_[current_];
    phase_ = segment.phase;
    const double tau = static_cast<double>(now_us - segment_start_us_) /
                       static_cast<double>(std::max<int64_t>(segment.duration_us, 1));
    const double s = minimum_jerk(tau);
    for (size_t i = 0; i < 2; ++i) {
      last_target_[i].pitch_rad =
          segment_from_[i].pitch_rad + s * (segment.target[i].pitch_rad - segment_from_[i].pitch_rad);
      last_target_[i].yaw_rad =
          segment_from_[i].yaw_rad + s * (segment.target[i].yaw_rad - segment_from_[i].yaw_rad);
    }
  }
  // While carrying, a hand that reaches its closed target has lost the box.
  if ((phase_ == ArmPhase::lifting || phase_ == ArmPhase::holding) && grasped_ &&
      !grip_sensed(measured)) {
    grasped_ = false;
    ++counters_.grasps_failed;
    clear(now_us);
    append(ArmPhase::failed, both(config_.reach_pitch_rad, config_.open_yaw_rad), config_.close_s);
    append_return_to_idle(ArmPhase::failed);
    phase_ = ArmPhase::failed;
  }
  return last_target_;
}

}  // namespace fogbot::sim
