// The pickup checkpoint: a pickup encoded, decoded and restored into a fresh session (or relay, or
// controller in the kinematic closed loop) of the same configuration continues exactly as the
// original, in every phase and every state of the tag search; and its size.
#include "server/robot_checkpoint.hpp"

#include <stdexcept>
#include <variant>

#include <gtest/gtest.h>

#include "server/relay.hpp"
#include "tests/server/checkpoint_scenarios.hpp"
#include "tests/server/handover_rig.hpp"
#include "tests/server/ibvs/kinematic_loop.hpp"

namespace fogbot::server {
namespace {

using namespace testing;

TEST(RobotCheckpoint, RestoredInEveryPhaseAndSearchStateItContinuesBitForBit) {
  const std::vector<CheckpointScenario> scenarios = checkpoint_scenarios();
  EXPECT_EQ(scenarios.size(), 14u);
  for (const CheckpointScenario& s : scenarios) expect_resumes_alike(s, 0);
}

TEST(RobotCheckpoint, ARelayResumesAPickupFromTheBytesAndSendsWhatTheFirstWouldHave) {
  // The first relay runs the pickup four periods; its checkpoint goes through the bytes to a second
  // relay that has the same sessions but no pickup. From there both send the same datagrams, period
  // by period, to the end of the pickup.
  RelayRig first = rig_with_pickup();
  for (int k = 0; k < 4; ++k) pickup_period(first, k);
  const RobotCloudState state = first.relay.export_robot(kRobot);
  ASSERT_TRUE(state.pickup.active());
  const std::vector<std::uint8_t> bytes = encode_checkpoint(state);
  const CheckpointDecode decoded = decode_checkpoint(bytes);
  ASSERT_EQ(decoded.error, CheckpointError::none) << decoded.field;
  ASSERT_TRUE(decoded.checkpoint.has_value());
  EXPECT_EQ(decoded.checkpoint->robot_id, kRobot);

  RelayRig second;
  second.now = first.now;
  RobotCloudState route_only{kRobot, state.route, PickupSession(kRobot, second.relay.config().pickup), {}, {}};
  ASSERT_TRUE(second.relay.adopt_robot(route_only));
  ASSERT_FALSE(second.relay.export_robot(kRobot).pickup.active());
  ASSERT_TRUE(second.relay.adopt_checkpoint(*decoded.checkpoint, 0));
  EXPECT_TRUE(second.relay.export_robot(kRobot).pickup.active());

  expect_same_to_the_end(first, second, 4);
}

TEST(RobotCheckpoint, ARelayRefusesAShiftBeyondTheBoundAndKeepsItsPickup) {
  RelayRig first = rig_with_pickup();
  pickup_period(first, 0);
  const RobotCheckpoint checkpoint = checkpoint_of(first.relay.export_robot(kRobot));
  RelayRig second;
  EXPECT_FALSE(second.relay.adopt_checkpoint(checkpoint, kMaxCheckpointShiftUs + 1));
  EXPECT_FALSE(second.relay.adopt_checkpoint(checkpoint, -kMaxCheckpointShiftUs - 1));
  EXPECT_FALSE(second.relay.export_robot(kRobot).pickup.active());
  EXPECT_TRUE(second.relay.adopt_checkpoint(checkpoint, kMaxCheckpointShiftUs));
  EXPECT_TRUE(second.relay.export_robot(kRobot).pickup.active());
}

// The kinematic closed loop (a simulated robot, camera, delays and a carried box): at every
// controller step the controller is replaced by a fresh one restored from its checkpoint's bytes.
// Every trial ends exactly as the same trial without the replacements: the same outcome, times,
// attempts and errors.
TEST(RobotCheckpoint, AClosedLoopPickupRestoredAtEveryStepEndsAsWithoutCheckpoints) {
  using ibvs::testing::LoopResult;
  using ibvs::testing::LoopScenario;
  const ibvs::PickupConfig config;
  const ibvs::CameraModel camera;
  std::vector<LoopScenario> trials(4);
  trials[0].seed = 3;
  trials[1].seed = 5;
  trials[1].target_speed_mps = 0.3;  // a carried box: prediction and feed-forward
  trials[2].seed = 7;
  trials[2].move_box_during_grasp_m = 0.15;  // the box moved: back-off and retry
  trials[3].seed = 9;
  trials[3].frame_drop = 0.4;  // the tag lost now and then
  trials[3].delay_s = 0.5;
  int restores = 0;
  bool saw_retry = false, saw_lost = false;
  for (const LoopScenario& trial : trials) {
    const LoopResult plain = ibvs::testing::run_loop(trial, config, camera);
    const LoopResult resumed = ibvs::testing::KinematicLoop(trial, config, camera)
                                   .run([&](ibvs::PickupController& controller, std::int64_t) {
                                     RobotCheckpoint c;
                                     c.pickup.controller = controller.state();
                                     const CheckpointDecode d = decode_checkpoint(encode_checkpoint(c));
                                     ASSERT_TRUE(d.checkpoint.has_value()) << d.field;
                                     ibvs::PickupController fresh(config, camera);
                                     fresh.restore(d.checkpoint->pickup.controller);
                                     controller = fresh;
                                     ++restores;
                                   });
    SCOPED_TRACE(trial.seed);
    EXPECT_EQ(plain.done, resumed.done);
    EXPECT_EQ(plain.final_phase, resumed.final_phase);
    EXPECT_EQ(plain.grasp_attempts, resumed.grasp_attempts);
    EXPECT_EQ(plain.retries, resumed.retries);
    EXPECT_EQ(plain.saw_lost, resumed.saw_lost);
    EXPECT_EQ(plain.time_to_done_s, resumed.time_to_done_s);
    EXPECT_EQ(plain.time_to_first_commit_s, resumed.time_to_first_commit_s);
    EXPECT_EQ(plain.commit_error_x_px, resumed.commit_error_x_px);
    EXPECT_EQ(plain.commit_error_y_px, resumed.commit_error_y_px);
    EXPECT_EQ(plain.commit_error_size_px, resumed.commit_error_size_px);
    EXPECT_EQ(plain.max_overshoot_m, resumed.max_overshoot_m);
    EXPECT_EQ(plain.size_swings, resumed.size_swings);
    saw_retry = saw_retry || plain.retries > 0;
    saw_lost = saw_lost || plain.saw_lost;
  }
  EXPECT_GT(restores, 100);
  EXPECT_TRUE(saw_retry) << "no trial went through a back-off";
  EXPECT_TRUE(saw_lost) << "no trial lost the tag";
}

TEST(RobotCheckpoint, SizeIsUnderFourKilobytesForAPickupAndNeverBeyondTheBound) {
  // A pickup that saw the tag five times, lost it, and has searched for 24 s: the odometry history is
  // full (128 samples of telemetry floats, 24 bytes each), the tracker reset when the tag was lost,
  // no frame pending after the step, the search gone on as the return in front of the tag, with two
  // ROI tracks:
  //   version 1 + robot 4 + session 37
  //   + controller: phase 1 + status 90 + counters 80 + history 2 + 128 * 24 + tracker 3 * 1
  //     + sighting 1 + 37 + place 1 + 26 + dwell 4 + grasp 58 + search 1 + pending 1
  //     + times and lock 44 = 3,422
  //   + ROI 26 + 2 * 81 = 188                                                      -> 3,651 bytes,
  // and the return's state (the search's start and side, stage, times, start pose, goal,
  // direction, viewpoint and heading) 106 more: 3,757.
  // With an initialised tracker (a tag in view) it is 3 * 60 bytes more.
  SessionRig rig{PickupSessionConfig{}};
  rig.start();
  for (int k = 0; k < 5; ++k) rig.tick(319.5, 239.5, 150);
  for (int k = 0; k < 130; ++k) {
    rig.odom_heading_rad = 0.01F * static_cast<float>(k);
    rig.no_frame();
    rig.step();
  }
  RobotCheckpoint c = checkpoint_of(rig);
  ASSERT_TRUE(c.pickup.active);
  ASSERT_EQ(c.pickup.controller.estimator.history.count, ibvs::MotionHistory::capacity);
  ASSERT_TRUE(std::holds_alternative<ibvs::TagSearch::Returning>(c.pickup.controller.search));
  c.roi.tracker.tracks.resize(2);
  c.roi.tracker.last_update_us = rig.now - 100'000;
  const std::size_t typical = encode_checkpoint(c).size();
  EXPECT_EQ(typical, 3'757u);
  RecordProperty("typical_bytes", static_cast<int>(typical));

  // The largest: every count at its capacity and every optional part present (see
  // kMaxCheckpointBytes), searching in its sweep: 1 + 4 + 91 + 6,308 + 5,210; a return is 40 bytes
  // more than a sweep (106 against 66), 11,654 at most.
  const std::size_t largest = encode_checkpoint(largest_checkpoint()).size();
  EXPECT_EQ(largest, 11'614u);
  EXPECT_LE(largest, kMaxCheckpointBytes);
  RecordProperty("largest_bytes", static_cast<int>(largest));
}

TEST(RobotCheckpoint, TheLargestCheckpointRoundTripsExactly) {
  const RobotCheckpoint c = largest_checkpoint();
  const std::vector<std::uint8_t> bytes = encode_checkpoint(c);
  const CheckpointDecode d = decode_checkpoint(bytes);
  ASSERT_EQ(d.error, CheckpointError::none) << d.field;
  EXPECT_EQ(encode_checkpoint(*d.checkpoint), bytes);
  EXPECT_EQ(d.checkpoint->pickup.controller.pending_count, ibvs::PickupController::pending_capacity);
  EXPECT_EQ(d.checkpoint->roi.tracker.tracks.size(), vision::kMaxRoiTracks);
  // The texts come from the codes, never from the bytes.
  EXPECT_STREQ(d.checkpoint->pickup.controller.status.reason, "tag left the view, searching");
  EXPECT_STREQ(d.checkpoint->pickup.controller.status.last_failure, "box moved during the grasp");
  EXPECT_EQ(d.checkpoint->pickup.final_status->status.reason, "grasp failed");
}

TEST(RobotCheckpoint, AStateBeyondACapacityIsNotWritten) {
  RobotCheckpoint c = largest_checkpoint();
  c.roi.tracker.tracks.resize(vision::kMaxRoiTracks + 1);
  EXPECT_THROW(encode_checkpoint(c), std::invalid_argument);
  c = largest_checkpoint();
  c.pickup.controller.pending_count = ibvs::PickupController::pending_capacity + 1;
  EXPECT_THROW(encode_checkpoint(c), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::server
