#include "server/ibvs/three_phase_law.hpp"

#include <algorithm>
#include <cmath>

#include "server/ibvs/gain_schedule.hpp"
#include "server/ibvs/interaction.hpp"

namespace fogbot::server::ibvs {
namespace {

double clamp_abs(double value, double limit) { return std::clamp(value, -limit, limit); }

}  // namespace

ThreePhaseLaw::ThreePhaseLaw(const PickupConfig& config, const CameraModel& camera)
    : config_(config), camera_(camera) {}

double ThreePhaseLaw::normal_steer_px(const Features& f) const {
  if (!f.off_normal_rad || config_.normal_steer_gain <= 0 || !(f.size_px > 0)) return 0;
  const double fill = f.size_px / config_.target_size_px;
  const double fade = std::clamp((config_.normal_steer_fade_to - fill) /
                                     (config_.normal_steer_fade_to - config_.normal_steer_fade_from),
                                 0.0, 1.0);
  return camera_.fx_px * fade * clamp_abs(config_.normal_steer_gain * *f.off_normal_rad, config_.normal_steer_max);
}

ThreePhaseLaw::Output ThreePhaseLaw::step(const Input& input) {
  Output out;
  out.phase = input.phase;
  const Features& f = input.features;
  // The paper's e = s - s* in pixels (eq. "visual_servo"); the law below uses it normalised.
  const double ex = f.centre_x_px - config_.target_x_px;
  const double ey = f.centre_y_px - config_.target_y_px;
  const double es = f.size_px - config_.target_size_px;
  out.error_x_px = ex;
  out.error_y_px = ey;
  out.error_size_px = es;

  const double period_s = 1.0 / config_.rate_hz;
  const double lambda = config_.schedule_gain
                            ? scheduled_lambda(config_.lambda_per_s, period_s, input.delay_s)
                            : config_.lambda_per_s;
  out.lambda_per_s = lambda;

  // Phase transitions (paper: phase 1 -> phase 2 once on the centre line with the target size);
  // fallback_factor is hysteresis, so noise at the tolerance does not toggle the phase.
  if (out.phase == Phase::approach && std::abs(ex) <= config_.tolerance_x_px &&
      std::abs(es) <= config_.tolerance_size_px) {
    out.phase = Phase::align_height;
    dwell_count_ = 0;
  } else if (out.phase == Phase::align_height &&
             (std::abs(ex) > config_.fallback_factor * config_.tolerance_x_px ||
              std::abs(es) > config_.fallback_factor * config_.tolerance_size_px)) {
    out.phase = Phase::approach;
    dwell_count_ = 0;
  }
  // Commit (paper phase 3) only on fresh frames, within commit_fraction of the tolerances (a margin
  // for noise and the motion still in flight), and on a slow target; a coasting step neither counts
  // nor resets the dwell.
  Reason reason = out.phase == Phase::approach ? Reason::centring : Reason::aligning_height;
  if (out.phase == Phase::align_height &&
      within_tolerance(config_, ex, ey, es, config_.commit_fraction) && !input.coasting) {
    if (input.target_slow) {
      ++dwell_count_;
      reason = Reason::dwelling;
      if (dwell_count_ >= config_.dwell_steps) {
        // Phase 3: commit. Zero velocity, grasp requested until the robot reports.
        out.phase = Phase::grasp;
        out.reason = Reason::grasp_requested;
        out.command.grasp = true;
        return out;
      }
    } else {
      dwell_count_ = 0;
      reason = Reason::target_moving;
    }
  } else if (!input.coasting) {
    dwell_count_ = 0;
  }
  if (input.coasting) reason = Reason::coasting;
  out.reason = reason;

  // s and s*: normalised centre and the depth feature a_n = Z (docs/ibvs.md, "Depth feature").
  const ServoFeatures current{(f.centre_x_px - camera_.cx_px) / camera_.fx_px,
                              (f.centre_y_px - camera_.cy_px) / camera_.fy_px,
                              camera_.fx_px * config_.tag_size_m / f.size_px};
  // Phase 1 holds the tag off centre on the side that turns the robot toward the tag's normal (the
  // camera to the right of the normal: the tag right of centre, the robot turned left of it), so the
  // approach curves onto the normal instead of arriving along the line of sight far off it.
  const double steer_x_px =
      out.phase == Phase::approach && input.target_speed_mps <= config_.normal_steer_max_target_mps ? normal_steer_px(f) : 0.0;
  out.steer_x_px = steer_x_px;
  const ServoFeatures desired{(config_.target_x_px + steer_x_px - camera_.cx_px) / camera_.fx_px,
                              (config_.target_y_px - camera_.cy_px) / camera_.fy_px,
                              camera_.fx_px * config_.tag_size_m / config_.target_size_px};
  const Eigen::Vector3d feed_forward = target_feature_rate(current, input.target_velocity_camera);

  const double half = 0.5 * f.size_px;
  const double margin_x = std::min(f.centre_x_px - half, camera_.width_px - 1 - (f.centre_x_px + half));
  const double margin_y = std::min(f.centre_y_px - half, camera_.height_px - 1 - (f.centre_y_px + half));

  RobotVelocity v;
  if (out.phase == Phase::approach) {
    // Paper phase 1: rows (x, a_n), columns (v_z, w_y).
    v = servo_velocity(current, desired, lambda, ServoMode::centre_line_and_size, feed_forward);
    // Keep the tag in view vertically: phase 1 borrows phase 2's height rate, weighted up as the tag's
    // box nears the top or bottom edge (0 beyond two margins, 1 at the edge).
    if (config_.edge_margin_px > 0) {
      const double weight = std::clamp(1.0 - margin_y / (2.0 * config_.edge_margin_px), 0.0, 1.0);
      if (weight > 0) {
        v.height_rate_mps =
            weight * servo_velocity(current, desired, lambda, ServoMode::full, feed_forward).height_rate_mps;
      }
    }
  } else {
    // Paper phase 2, holding x and size as well (a carried box keeps moving): the full 3x3 law.
    v = servo_velocity(current, desired, lambda, ServoMode::full, feed_forward);
  }
  // Slow down forward motion as the tag nears an edge, so it stays in view while yaw and height
  // re-centre it.
  if (config_.edge_margin_px > 0 && v.linear_mps > 0) {
    v.linear_mps *= std::clamp(std::min(margin_x, margin_y) / config_.edge_margin_px, 0.0, 1.0);
  }
  out.command.linear_mps = static_cast<float>(clamp_abs(v.linear_mps, config_.max_linear_mps));
  out.command.yaw_rate_radps = static_cast<float>(clamp_abs(v.yaw_rate_radps, config_.max_yaw_rate_radps));
  out.command.height_rate_mps =
      static_cast<float>(clamp_abs(v.height_rate_mps, config_.max_height_rate_mps));
  return out;
}

}  // namespace fogbot::server::ibvs
