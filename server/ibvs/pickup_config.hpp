#pragma once
// The pickup controller's configuration: every tunable with its default, validated once by the
// controller at construction. docs/ibvs.md, "Parameters", gives the source of each default.
#include <cstdint>

#include "server/ibvs/geometry.hpp"

namespace fogbot::server::ibvs {

/// All tunables; the defaults are the paper's robot (docs/ibvs.md, "Parameters", gives each source).
struct PickupConfig {
  double tag_size_m = 0.16;
  double target_size_px = 192;  // 600 px * 0.16 m / 0.5 m: the tag's size at the grasp spot
  double target_x_px = 319.5;   // where the tag centre must be at the grasp spot (image centre)
  double target_y_px = 239.5;
  double tolerance_x_px = 10;
  double tolerance_y_px = 10;
  double tolerance_size_px = 7.5;  // about 4 % of 192 px
  double lambda_per_s = 1.25;      // nominal gain: critically damped at 5 Hz with one period of delay
  double rate_hz = 5;
  int64_t coast_us = 600'000;             // servo on the prediction this long after the last sighting
  int64_t frame_timeout_us = 1'500'000;   // no frame at all (visible or not) this long: lost
  // Search after the coast. Which side first: the side the tracker predicts a moving tag on now,
  // else where the last estimate left (its box within edge_margin_px of the left or right edge),
  // else, after an occlusion, the side it was more than a tolerance off centre, else left. Bigger
  // than search_too_close_factor times the target size -> reverse up to search_reverse_m, first when
  // the side is unknown, else while turning. A slow tag that vanished mid-image (an occlusion) is
  // waited for in place for occlusion_wait_us, then searched, reversing if it was over half the
  // target size (to widen the view). The turn sweeps: search_sweep_rad toward the first side, back
  // across the start heading to search_sweep_rad on the other side, then on round that way. A search
  // that finds nothing in search_timeout_us goes on as the full scan, which ends the pickup
  // ("tag not found") when it finds nothing either (0: no search, "lost, waiting").
  int64_t occlusion_wait_us = 1'500'000;
  double search_yaw_rate_radps = 0.5;
  double search_sweep_rad = 1.0;
  int64_t search_timeout_us = 20'000'000;
  // 0.75: the tag nearer than 0.6 m (213 px target at 0.45 m), where the view is only +-0.34 m wide.
  // At 1.3 a robot that coasted up to a person standing 0.3 m from the camera turned in place there,
  // and passed the tag, too close to detect, twice (a traced carrier trial).
  double search_too_close_factor = 0.75;
  double search_reverse_m = 1.0;
  double search_reverse_speed_mps = 0.35;
  // Going back in front of the tag (docs/ibvs.md, "Going back in front of the tag"): when the sweep
  // has turned both ways without a sighting, and the tag's place is known (TargetEstimator::
  // tag_place, a static tag), drive by odometry to the point search_return_standoff_m out on the
  // tag's normal and face the tag (turn to face the point, drive, turn to face the tag); nearer
  // than search_near_field_m to the tag (the camera cannot see it there), back off along the normal
  // (straight out from the tag when beside or behind it) to that distance first. At
  // search_return_speed_mps, at most search_return_max_m of planned path (farther: the sweep goes
  // round as before) and search_return_timeout_us (0: no return); after it, the full scan.
  double search_return_standoff_m = 1.5;
  double search_near_field_m = 0.6;
  double search_return_speed_mps = 0.3;
  double search_return_max_m = 4.0;
  int64_t search_return_timeout_us = 30'000'000;
  double max_linear_mps = 0.4;
  double max_yaw_rate_radps = 0.8;
  double max_height_rate_mps = 0.1;
  int dwell_steps = 3;                    // consecutive in-tolerance steps before committing
  double commit_fraction = 0.7;  // commit only within this fraction of the tolerances (noise margin)
  int max_retries = 2;
  bool predict = true;        // odometry compensation + target prediction (+ feed-forward); only
                              // while odometry is fresher than frame_timeout_us
  bool schedule_gain = true;  // gain scheduled against the measured delay
  bool feed_forward = true;   // cancel the predicted target motion (needs predict)
  int target_tag_id = -1;     // -1: the first visible tag after start is locked on
  double max_target_speed_mps = 0.05;  // "the target is slow" for committing
  double edge_margin_px = 40;          // slow down when the tag's box is closer than this to an edge
  double fallback_factor = 3;          // align_height -> approach when x or size error > factor * tol
  // Steering onto the tag's normal in phase 1 (docs/ibvs.md, "Onto the normal"): the tag is held
  // normal_steer_gain * (angle off the normal) off the image centre (normalised, at most
  // normal_steer_max), on the side that turns the robot toward the normal, while the tag is smaller
  // than normal_steer_fade_from of the target size, fading to none at normal_steer_fade_to; not for a
  // target the tracker sees moving faster than normal_steer_max_target_mps (a person walking with
  // the box; the tracker's estimate of a static box reads up to about 0.35 m/s while the robot
  // drives, so the commit's 0.05 m/s would switch it on and off); 0 gain: along the line of sight,
  // as the paper.
  double normal_steer_gain = 1.0;
  double normal_steer_max = 0.3;
  double normal_steer_fade_from = 0.5;
  double normal_steer_fade_to = 0.8;
  double normal_steer_max_target_mps = 0.5;
  double normal_min_edge_difference = 0.02;  // off_normal_from_corners' threshold
  double box_moved_factor = 2;         // during grasp: error > factor * tol on box_moved_frames frames
  int box_moved_frames = 2;
  double backoff_distance_m = 0.25;
  double backoff_speed_mps = 0.15;
  int64_t grasp_timeout_us = 15'000'000;
  int64_t pickup_timeout_us = 180'000'000;
  int64_t default_round_trip_us = 200'000;  // until set_round_trip_us() is called
  int64_t robot_response_us = 150'000;  // the robot's velocity response lag, added to the loop delay
  double pixel_noise_px = 1.0;              // detection noise, for the tracker's measurement variance
  double target_accel_noise_mps2 = 0.5;     // a person carrying the box
  double max_target_speed_estimate_mps = 1.0;  // feed-forward is clamped to this
};

/// Throws std::invalid_argument with the offending field unless the config is consistent.
void validate(const PickupConfig& config, const CameraModel& camera);

/// The errors (pixels) lie within `factor` times the tolerances on every axis (inclusive).
bool within_tolerance(const PickupConfig& config, double error_x_px, double error_y_px,
                      double error_size_px, double factor);

}  // namespace fogbot::server::ibvs
