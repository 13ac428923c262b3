#pragma once
// Test support for the pickup checkpoint tests: a PickupSession driven by hand (a frame of the tag
// captured 100 ms before each 5 Hz step, telemetry with the rig's odometry at every step, the arms'
// phase as the test sets it), all times offset by `offset_us` so that a rig can play another node's
// clock; the checkpoint's round trip (encode, decode, shift, restore); and the comparison of two
// rigs' outputs, step by step.
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include <gtest/gtest.h>

#include "server/pickup_session.hpp"
#include "server/robot_checkpoint.hpp"

namespace fogbot::server::testing {

inline constexpr std::uint32_t kCheckpointRobot = 10;
inline constexpr std::int64_t kStepUs = 200'000;  // 5 Hz

/// The controller's law alone (as tests/server/ibvs/pickup_rig.hpp's plain_config), at 5 Hz.
inline PickupSessionConfig plain_session_config() {
  PickupSessionConfig c;
  c.controller.predict = false;
  c.controller.schedule_gain = false;
  c.controller.robot_response_us = 0;
  c.controller.lambda_per_s = 1.0;
  return c;
}

struct SessionRig {
  explicit SessionRig(PickupSessionConfig config = PickupSessionConfig{}, std::int64_t offset_us = 0)
      : session(kCheckpointRobot, config), offset(offset_us), now(1'000'000 + offset_us) {
    session.on_round_trip(0);
  }
  void start() {
    out.clear();
    session.start(now, 41, -1, out);
  }
  /// A detection captured 100 ms ago (or its absence).
  void frame(double u, double v, double size, bool visible = true) {
    session.on_features(ibvs::Features{visible, u, v, size, 7, now - 100'000, std::nullopt});
  }
  void no_frame() { frame(0, 0, 0, false); }
  /// Telemetry (the rig's odometry and arms), then one cloud step; the output is this step's.
  PickupStep step() {
    protocol::Telemetry tel;
    tel.odom_x_m = odom_x_m;
    tel.odom_heading_rad = odom_heading_rad;
    tel.height_m = 0.5F;
    tel.arm_phase = arms;
    tel.box_grasped = grasped;
    session.on_telemetry(tel, now, now);
    out.clear();
    const PickupStep s = session.step(now, 40'000, out);
    now += kStepUs;
    return s;
  }
  PickupStep tick(double u, double v, double size) {
    frame(u, v, size);
    return step();
  }
  [[nodiscard]] ibvs::PickupStatus status() const { return session.controller().status(); }

  PickupSession session;
  PickupOutput out;
  std::int64_t offset;
  std::int64_t now;
  float odom_x_m = 0;
  float odom_heading_rad = 0;
  protocol::ArmPhase arms = protocol::ArmPhase::idle;
  bool grasped = false;
};

inline RobotCheckpoint checkpoint_of(const SessionRig& rig) {
  RobotCheckpoint c;
  c.robot_id = kCheckpointRobot;
  c.pickup = rig.session.checkpoint();
  return c;
}

/// Encodes the rig's session, decodes it, shifts it by delta_us and restores it into a fresh rig of
/// the same configuration whose clock runs delta_us ahead; the rig's odometry and arms are copied.
inline SessionRig restored(const SessionRig& from, std::int64_t delta_us = 0) {
  const std::vector<std::uint8_t> bytes = encode_checkpoint(checkpoint_of(from));
  CheckpointDecode decoded = decode_checkpoint(bytes);
  EXPECT_EQ(decoded.error, CheckpointError::none) << decoded.field;
  SessionRig to(from.session.config(), from.offset + delta_us);
  to.now = from.now + delta_us;
  to.odom_x_m = from.odom_x_m;
  to.odom_heading_rad = from.odom_heading_rad;
  to.arms = from.arms;
  to.grasped = from.grasped;
  if (decoded.checkpoint) {
    EXPECT_TRUE(shift_times(*decoded.checkpoint, delta_us));
    to.session.restore(decoded.checkpoint->pickup);
  }
  return to;
}

/// The largest checkpoint there can be, and valid: every count at its capacity (128 odometry samples
/// in doubles, 16 pending frames, 64 ROI tracks), every optional part present (a sighting, an
/// initialised tracker, a sweep that reverses, a final status, a last failure). Every time differs
/// from every other, so a test can tell each one apart.
inline RobotCheckpoint largest_checkpoint() {
  RobotCheckpoint c;
  c.robot_id = kCheckpointRobot;
  PickupCheckpoint& p = c.pickup;
  p.active = true;
  p.started_us = 1'000'001;
  p.last_phase = ibvs::Phase::lost;
  p.pickup_id = 41;
  p.pickup_seq = 77;
  p.arm_seq = 3;
  p.grasp_sent = true;
  p.final_status = PickupFinalStatus{{}, ibvs::Reason::grasp_failed, 1'000'002};
  p.final_status->status.phase = protocol::PickupPhase::failed;
  p.final_status->status.pickup_id = 40;
  ibvs::PickupController::State& s = p.controller;
  s.phase = ibvs::Phase::lost;
  s.status.reason_code = ibvs::Reason::searching;
  s.status.last_failure_code = ibvs::Reason::box_moved;
  s.status.size_px = 123.456;
  s.status.tag_id = 7;
  s.counters.steps = 99;
  auto& history = s.estimator.history;
  history.count = ibvs::MotionHistory::capacity;
  for (std::size_t i = 0; i < history.count; ++i) {
    const double x = 0.1 * static_cast<double>(i);  // not a float: written as doubles
    history.samples[i] = ibvs::RobotMotion{2'000'000 + 50'000 * static_cast<std::int64_t>(i), x, -x, 0.01, 0.5};
  }
  for (auto& axis : s.estimator.tracker.axes) {
    axis.initialised = true;
    axis.updates = 4;
    axis.last_us = 1'000'003;
    axis.state = {1.5, -0.1};
    axis.covariance << 0.01, 0.001, 0.001, 0.02;
  }
  s.estimator.has_sighting = true;
  s.estimator.last_sighting = ibvs::Features{true, 320, 240, 100, 7, 1'000'004, std::nullopt};
  s.estimator.place = ibvs::TagPlace{1.25, -0.5, 0.3, true, false};
  s.law.dwell_count = 2;
  s.grasp = ibvs::GraspSupervisor::State{1, 1'000'005, 1, false, 1'000'006, {0.1, 0.2, 0.3, 0.4}, true};
  s.search = ibvs::TagSearch::Sweeping{{1'000'007, -1.0}, ibvs::RobotPose{0.5, 0.6, 0.7, 0.8},
                                       ibvs::TagSearch::Leg::back_across, 1'000'008, 0.25};
  s.pending_count = ibvs::PickupController::pending_capacity;
  for (std::size_t i = 0; i < s.pending_count; ++i) {
    s.pending[i] = ibvs::Features{i % 2 == 0, 300, 200, 90, 7, 3'000'000 + static_cast<std::int64_t>(i), std::nullopt};
  }
  s.newest_arrived_capture_us = 3'000'015;
  s.start_us = 1'000'009;
  s.rtt_us = 60'000;
  s.locked_tag_id = 7;
  s.newest_frame_capture_us = 1'000'010;
  s.lost_since_us = 1'000'011;
  c.roi.frame_size = {640, 480};
  c.roi.frames_since_full = 4;
  c.roi.next_band = 1;
  c.roi.tracker.last_update_us = 1'000'012;
  c.roi.tracker.tracks.resize(vision::kMaxRoiTracks);
  for (std::size_t i = 0; i < c.roi.tracker.tracks.size(); ++i) {
    vision::TagTrack& t = c.roi.tracker.tracks[i];
    t.last.id = static_cast<int>(i);
    t.last.size_px = 40;
    t.last_capture_us = 4'000'000 + static_cast<std::int64_t>(i);
    t.has_velocity = true;
  }
  return c;
}

/// A message with its origin time moved back by delta_us (the shifted rig's clock runs ahead).
inline protocol::Message unshifted(protocol::Message message, std::int64_t delta_us) {
  if (auto* d = std::get_if<protocol::Drive>(&message)) d->origin_time_us -= delta_us;
  if (auto* s = std::get_if<protocol::Stop>(&message)) s->origin_time_us -= delta_us;
  return message;
}

/// The two rigs' last steps and outputs are the same, bit for bit (b's times delta_us ahead).
inline void expect_same_step(const PickupStep& a, const PickupStep& b, const SessionRig& ra, const SessionRig& rb,
                             int k, std::int64_t delta_us = 0) {
  EXPECT_EQ(a.stepped, b.stepped) << k;
  EXPECT_EQ(a.command.linear_mps, b.command.linear_mps) << k;
  EXPECT_EQ(a.command.yaw_rate_radps, b.command.yaw_rate_radps) << k;
  EXPECT_EQ(a.command.height_rate_mps, b.command.height_rate_mps) << k;
  EXPECT_EQ(a.command.grasp, b.command.grasp) << k;
  EXPECT_EQ(a.command.abort_grasp, b.command.abort_grasp) << k;
  EXPECT_EQ(a.ended, b.ended) << k;
  EXPECT_EQ(a.duration_s, b.duration_s) << k;
  const ibvs::PickupStatus& sa = a.status;
  const ibvs::PickupStatus& sb = b.status;
  EXPECT_EQ(sa.phase, sb.phase) << k;
  EXPECT_EQ(sa.reason_code, sb.reason_code) << k;
  EXPECT_STREQ(sa.reason, sb.reason) << k;
  EXPECT_STREQ(sa.last_failure, sb.last_failure) << k;
  EXPECT_EQ(sa.tag_id, sb.tag_id) << k;
  EXPECT_EQ(sa.retries, sb.retries) << k;
  for (const auto field : {&ibvs::PickupStatus::size_px, &ibvs::PickupStatus::error_x_px,
                           &ibvs::PickupStatus::error_y_px, &ibvs::PickupStatus::error_size_px,
                           &ibvs::PickupStatus::centre_x_px, &ibvs::PickupStatus::centre_y_px,
                           &ibvs::PickupStatus::lambda_used, &ibvs::PickupStatus::delay_s,
                           &ibvs::PickupStatus::elapsed_s, &ibvs::PickupStatus::target_speed_mps}) {
    EXPECT_EQ(std::memcmp(&(sa.*field), &(sb.*field), sizeof(double)), 0) << k;
  }
  ASSERT_EQ(ra.out.to_robot.size(), rb.out.to_robot.size()) << k;
  for (std::size_t i = 0; i < ra.out.to_robot.size(); ++i) {
    EXPECT_EQ(ra.out.to_robot[i], unshifted(rb.out.to_robot[i], delta_us)) << k << " message " << i;
  }
  EXPECT_EQ(ra.out.to_operators, rb.out.to_operators) << k;
  EXPECT_EQ(ra.out.log, rb.out.log) << k;
}

}  // namespace fogbot::server::testing
