// A robot's own camera at the server: its CameraInfo stored, acknowledged and applied to its pickup
// (config_for_camera), deferred while a pickup runs (but a pickup started before the robot's first
// camera starts over with it), carried in its cloud-side state, and taken by a
// pickup resumed from another node's checkpoint.
#include <gtest/gtest.h>

#include "server/robot_camera_config.hpp"
#include "server/robot_checkpoint.hpp"
#include "tests/server/relay_rig.hpp"

namespace fogbot::server {
namespace {

using testing::all_of;
using testing::kRobot;
using testing::kOperator;
using testing::kOtherRobot;
using testing::RelayRig;

// A webcam at 1280x720 with f = 900 px and a barrel lens, a 0.10 m tag grasped from 0.5 m:
// 900 * 0.10 / 0.5 = 180 px.
camera::RobotCamera webcam() {
  camera::RobotCamera c;
  c.model.width_px = 1280;
  c.model.height_px = 720;
  c.model.fx_px = 900;
  c.model.fy_px = 901;
  c.model.cx_px = 645;
  c.model.cy_px = 355;
  c.model.k1 = -0.2;
  c.model.k2 = 0.05;
  c.pickup = camera::PickupGeometry{3, 0.10, 180, 0.30};
  return c;
}

TEST(ConfigForCamera, ThePinholeModelTheRobotsGeometryAndTheTargetAtTheImageCentre) {
  PickupSessionConfig base;
  base.controller.target_size_px = 200;
  base.controller.tolerance_size_px = 8;  // 4 % of 200
  const PickupSessionConfig c = config_for_camera(base, webcam());
  EXPECT_FALSE(c.camera.distorted());
  EXPECT_EQ(c.camera.fx_px, 900);
  EXPECT_EQ(c.camera.width_px, 1280);
  EXPECT_EQ(c.controller.tag_size_m, 0.10);
  EXPECT_EQ(c.controller.target_size_px, 180);
  EXPECT_EQ(c.controller.target_tag_id, 3);
  EXPECT_DOUBLE_EQ(c.controller.tolerance_size_px, 7.2);  // 4 % of 180
  // The default target is the 640x480 image's centre (319.5, 239.5): now 1280x720's, (639.5, 359.5).
  EXPECT_DOUBLE_EQ(c.controller.target_x_px, 639.5);
  EXPECT_DOUBLE_EQ(c.controller.target_y_px, 359.5);
  // The server's own tunables stay.
  EXPECT_EQ(c.controller.lambda_per_s, base.controller.lambda_per_s);
  EXPECT_EQ(c.pickup_ttl_ms, base.pickup_ttl_ms);
}

TEST(RobotCamera, ACameraInfoIsAcknowledgedStoredLoggedOnceAndConfiguresThePickup) {
  RelayRig rig;
  rig.robot(kRobot);
  EXPECT_EQ(rig.relay.robot_camera(kRobot), nullptr);
  EXPECT_EQ(rig.deliver(kRobot, protocol::CameraInfo{42, webcam()}), Delivery::handled);
  EXPECT_EQ(rig.out.log.size(), 1u);  // "robot 10 camera: 1280x720 ..."
  const auto sent = rig.take();
  const auto acks = all_of<protocol::CameraInfoAck>(sent, kRobot);
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].revision, 42u);
  ASSERT_NE(rig.relay.robot_camera(kRobot), nullptr);
  EXPECT_EQ(*rig.relay.robot_camera(kRobot), webcam());
  EXPECT_EQ(rig.relay.counters().camera_infos, 1u);
  const RobotCloudState state = rig.relay.export_robot(kRobot);
  EXPECT_EQ(state.pickup.config().controller.target_size_px, 180);
  EXPECT_EQ(state.pickup.config().camera.fx_px, 900);
  // The repeat (the edge sends until the ack arrives) is acknowledged again but changes nothing.
  rig.deliver(kRobot, protocol::CameraInfo{42, webcam()});
  EXPECT_EQ(all_of<protocol::CameraInfoAck>(rig.out.messages, kRobot).size(), 1u);
  EXPECT_TRUE(rig.out.log.empty());
  // The other robot keeps the server's defaults.
  EXPECT_EQ(rig.relay.export_robot(kOtherRobot).pickup.config().camera.fx_px, 600);
}

TEST(RobotCamera, ACameraTheServerCannotUseIsRefusedUnacknowledgedAndCounted) {
  // The server's target sits 280.5 px right of its 640 px image's centre (319.5 + 280.5 = 600); a
  // 320x240 camera (which the decoder takes: 300 * 0.16 / 100 = 0.48 m) would put it at 159.5 +
  // 280.5 = 440, outside its image: the controller refuses, so the relay does.
  RelayConfig config;
  config.pickup.controller.target_x_px = 600;
  RelayRig rig(AccessList{}, config);
  rig.robot(kRobot);
  camera::RobotCamera small;
  small.model.width_px = 320;
  small.model.height_px = 240;
  small.model.fx_px = small.model.fy_px = 300;
  small.model.cx_px = 159.5;
  small.model.cy_px = 119.5;
  small.pickup.target_size_px = 100;
  ASSERT_EQ(small.problem(), nullptr);
  rig.deliver(kRobot, protocol::CameraInfo{7, small});
  ASSERT_EQ(rig.out.log.size(), 1u);
  EXPECT_NE(rig.out.log[0].find("camera refused"), std::string::npos) << rig.out.log[0];
  EXPECT_TRUE(all_of<protocol::CameraInfoAck>(rig.take(), kRobot).empty());
  EXPECT_EQ(rig.relay.counters().camera_infos_refused, 1u);
  EXPECT_EQ(rig.relay.robot_camera(kRobot), nullptr);
  EXPECT_EQ(rig.relay.export_robot(kRobot).pickup.config().camera.fx_px, 600);
}

TEST(RobotCamera, APickupStartedBeforeTheRobotsFirstCameraStartsOverWithItFromItsOwnStart) {
  // Under a lossy link the operator's start can arrive before the robot's CameraInfo: the pickup
  // began on the server's defaults, with no box tag (so the largest tag in view: a sticker on a wall
  // drew a robot 22 m away) and the default camera. The robot's camera restarts it with the robot's
  // box tag and camera, from its own start (its time-outs still count from there), the same id.
  RelayRig rig;
  rig.robot(kRobot);
  rig.op(kOperator, kRobot);
  rig.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  rig.take();
  const RobotCloudState before = rig.relay.export_robot(kRobot);
  ASSERT_TRUE(before.pickup.active());
  EXPECT_EQ(before.pickup.target_tag_id(), -1);  // the largest in view
  EXPECT_EQ(before.pickup.config().camera.fx_px, 600);
  rig.deliver(kRobot, protocol::CameraInfo{1, webcam()});
  EXPECT_EQ(rig.out.log.size(), 2u);  // started over, and the camera
  rig.take();
  const RobotCloudState after = rig.relay.export_robot(kRobot);
  ASSERT_TRUE(after.pickup.active());
  EXPECT_EQ(after.pickup.config().camera.fx_px, 900);
  EXPECT_EQ(after.pickup.target_tag_id(), 3);  // the robot's box tag
  EXPECT_EQ(after.pickup.checkpoint().started_us, before.pickup.checkpoint().started_us);
  EXPECT_EQ(after.pickup.checkpoint().pickup_id, before.pickup.checkpoint().pickup_id);
  EXPECT_EQ(after.pickup.controller().status().phase, ibvs::Phase::approach);
}

TEST(RobotCamera, APickupStartedOnANamedTagKeepsItWhenTheRobotsFirstCameraStartsItOver) {
  RelayRig rig;
  rig.robot(kRobot);
  rig.op(kOperator, kRobot);
  rig.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, 7, 1});
  rig.take();
  rig.deliver(kRobot, protocol::CameraInfo{1, webcam()});
  rig.take();
  const RobotCloudState after = rig.relay.export_robot(kRobot);
  EXPECT_EQ(after.pickup.config().camera.fx_px, 900);
  EXPECT_EQ(after.pickup.target_tag_id(), 7);  // the operator's, over the robot's box tag 3
}

// A robot with the webcam's camera and a pickup of its box tag started by the operator.
RelayRig rig_running_pickup_with_webcam() {
  RelayRig first;
  first.robot(kRobot);
  first.op(kOperator, kRobot);
  first.deliver(kRobot, protocol::CameraInfo{1, webcam()});
  first.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 1});
  first.take();
  return first;
}

TEST(RobotCamera, ARunningPickupKeepsTheRobotsCameraItStartedWithUntilTheNextStart) {
  RelayRig rig = rig_running_pickup_with_webcam();
  ASSERT_TRUE(rig.relay.export_robot(kRobot).pickup.active());
  camera::RobotCamera refocused = webcam();
  refocused.model.fx_px = refocused.model.fy_px = 950;
  rig.deliver(kRobot, protocol::CameraInfo{2, refocused});
  rig.take();
  EXPECT_EQ(rig.relay.export_robot(kRobot).pickup.config().camera.fx_px, 900);  // still the one it started with
  rig.deliver(kOperator, protocol::Mode{protocol::ModeKind::start_pickup, -1, 2});  // a restart
  rig.take();
  EXPECT_EQ(rig.relay.export_robot(kRobot).pickup.config().camera.fx_px, 950);
}

TEST(RobotCamera, TheCameraMovesWithTheRobotsCloudState) {
  RelayRig first;
  first.robot(kRobot);
  first.deliver(kRobot, protocol::CameraInfo{5, webcam()});
  const RobotCloudState state = first.relay.export_robot(kRobot);
  ASSERT_TRUE(state.camera.has_value());
  RelayRig second;
  EXPECT_TRUE(second.relay.adopt_robot(state));
  ASSERT_NE(second.relay.robot_camera(kRobot), nullptr);
  EXPECT_EQ(*second.relay.robot_camera(kRobot), webcam());
  EXPECT_EQ(second.relay.export_robot(kRobot).pickup.config().controller.target_size_px, 180);
}

// A pickup resumed from another node's checkpoint (server/robot_checkpoint.hpp) ran there with the
// robot's camera. Resumed where the CameraInfo is known, it takes that camera at once; resumed before
// the CameraInfo arrived (both follow the robot's hello over a lossy link), it takes the camera when
// it does, from where it is: neither restarts the pickup nor keeps the defaults to its end.
TEST(RobotCamera, APickupResumedWhereTheCameraIsKnownRunsWithItAtOnce) {
  RelayRig first = rig_running_pickup_with_webcam();
  const PickupCheckpoint running = first.relay.export_robot(kRobot).pickup.checkpoint();
  ASSERT_TRUE(running.active);
  RelayRig second;
  second.robot(kRobot);
  second.deliver(kRobot, protocol::CameraInfo{1, webcam()});
  second.take();
  ASSERT_TRUE(second.relay.adopt_checkpoint(checkpoint_of(first.relay.export_robot(kRobot)), 0));
  const PickupSession resumed = second.relay.export_robot(kRobot).pickup;
  EXPECT_TRUE(resumed.active());
  EXPECT_EQ(resumed.config().camera.fx_px, 900);
  EXPECT_EQ(resumed.config().controller.target_size_px, 180);
}

TEST(RobotCamera, APickupResumedBeforeTheCameraInfoTakesTheCameraWhenItArrives) {
  RelayRig first = rig_running_pickup_with_webcam();
  const PickupCheckpoint running = first.relay.export_robot(kRobot).pickup.checkpoint();
  RelayRig second;
  second.robot(kRobot);
  ASSERT_TRUE(second.relay.adopt_checkpoint(checkpoint_of(first.relay.export_robot(kRobot)), 0));
  EXPECT_EQ(second.relay.export_robot(kRobot).pickup.config().camera.fx_px, 600);  // nothing known yet
  second.deliver(kRobot, protocol::CameraInfo{1, webcam()});
  EXPECT_EQ(all_of<protocol::CameraInfoAck>(second.take(), kRobot).size(), 1u);
  const PickupSession resumed = second.relay.export_robot(kRobot).pickup;
  EXPECT_TRUE(resumed.active());
  EXPECT_EQ(resumed.config().camera.fx_px, 900);
  EXPECT_EQ(resumed.config().controller.target_size_px, 180);
  // The same pickup, not a new one: its start time and command numbers are the checkpoint's.
  EXPECT_EQ(resumed.checkpoint().started_us, running.started_us);
  EXPECT_EQ(resumed.checkpoint().pickup_seq, running.pickup_seq);
  // A later change of camera while it runs waits for the next start, as for any running pickup.
  camera::RobotCamera recalibrated = webcam();
  recalibrated.model.fx_px = 910;
  second.deliver(kRobot, protocol::CameraInfo{2, recalibrated});
  second.take();
  EXPECT_EQ(second.relay.export_robot(kRobot).pickup.config().camera.fx_px, 900);
}

}  // namespace
}  // namespace fogbot::server
