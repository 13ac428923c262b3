// The phase-3 grasp in the simulated world: success at the grasp spot within the stated
// tolerances (sim/scene_geometry.hpp), failure out of reach and when the carrier moves the box.
#include <cmath>

#include <gtest/gtest.h>

#include "sim/scene_geometry.hpp"
#include "sim/world.hpp"

namespace fogbot::sim {
namespace {

/// The default scene with the robot at the grasp spot and the box offset from it by (dx, dy, dz)
/// and rotated by dyaw.
SceneConfig at_spot(double dx = 0.0, double dy = 0.0, double dz = 0.0, double dyaw = 0.0) {
  SceneConfig config;
  config.camera = false;
  config.robot_start = {config.box_position_m.x() - scene::kGraspStandoffM, 0.0, 0.0};
  config.box_position_m += Eigen::Vector2d(dx, dy);
  config.box_height_m = scene::kBoxCentreHeightM + dz;
  config.box_yaw_rad = dyaw;
  return config;
}

/// Settles 1 s, grasps, runs `seconds` more.
void grasp(World& world, double seconds) {
  BalancerCommand command;
  command.height_m = world.config().start_height_m;
  world.set_command(command);
  world.step(1'000'000);
  command.arm = ArmAction::grasp;
  world.set_command(command);
  for (int i = 0; i < static_cast<int>(seconds / 0.005); ++i) world.step(5000);
}

bool picked_up(const World& world) {
  const GroundTruth t = world.truth();
  return t.box_clear_max_s >= 2.0 && !t.fallen && world.state().box_grasped &&
         world.state().arm == ArmPhase::holding;
}

TEST(WorldGrasp, LiftsTheBoxAtTheGraspSpot) {
  // Reach 1.5 s + close 1.0 s + check 0.3 s + lift 1.5 s = 4.3 s; 9 s leave > 4 s of holding.
  World world(at_spot());
  grasp(world, 9.0);
  const GroundTruth t = world.truth();
  EXPECT_TRUE(picked_up(world));
  EXPECT_TRUE(t.box_attached);
  EXPECT_GE(t.box_clear_of_support_s, 4.0);
  // Lifted: the box centre is more than 0.1 m above where it stood (0.60 m).
  EXPECT_GT(t.box_position_m.z(), scene::kBoxCentreHeightM + 0.1);
  EXPECT_EQ(world.controller().arms().counters().grasps_succeeded, 1u);
  EXPECT_EQ(world.counters().attachments, 1u);
}

TEST(WorldGrasp, AnActionSentForLessThanAControllerTickStillStarts) {
  // fogbot-edge sends an arm action for one of its ticks and `none` on the next; after a late tick
  // the next comes at once, before the world's 200 Hz controller has run: the action must not be lost.
  World world(at_spot());
  BalancerCommand command;
  command.height_m = world.config().start_height_m;
  world.set_command(command);
  world.step(1'000'000);
  // Right after a controller tick, so that the next 2 ms hold none.
  const auto ticks = world.counters().control_ticks;
  while (world.counters().control_ticks == ticks) world.step(1000);
  command.arm = ArmAction::grasp;
  world.set_command(command);
  world.step(1000);  // 1 ms: no controller tick yet
  ASSERT_EQ(world.counters().control_ticks, ticks + 1);
  command.arm = ArmAction::none;
  world.set_command(command);
  world.step(1000);
  world.set_command(command);
  for (int i = 0; i < 1000; ++i) world.step(5000);  // 5 s, as the edge does
  EXPECT_TRUE(world.state().box_grasped);
  EXPECT_NE(world.state().arm, ArmPhase::idle);
}

TEST(WorldGrasp, SucceedsWithinTheStatedTolerances) {
  const double f = scene::kGraspToleranceForwardM, l = scene::kGraspToleranceLateralM;
  const double h = scene::kGraspToleranceHeightM, y = scene::kGraspToleranceYawRad;
  for (const auto& offset : {Eigen::Vector4d(f, 0, 0, 0), Eigen::Vector4d(-f, 0, 0, 0),
                             Eigen::Vector4d(0, l, 0, 0), Eigen::Vector4d(0, -l, 0, 0),
                             Eigen::Vector4d(0, 0, h, 0), Eigen::Vector4d(0, 0, -h, 0),
                             Eigen::Vector4d(0, 0, 0, y)}) {
    World world(at_spot(offset[0], offset[1], offset[2], offset[3]));
    grasp(world, 7.5);
    EXPECT_TRUE(picked_up(world)) << "offset " << offset.transpose();
  }
}

TEST(WorldGrasp, AReachFarOffTheNormalLeavesTheBoxOnTheTableOrLiftsIt) {
  // Where the pickup of `fogbot-scenario --scenario anywhere --profile lte-bad --seed 31
  // --first-trial 16` committed its first grasp: 0.62 m from the box centre (the grasp spot: 0.70),
  // 43 degrees off the tag's normal (the grasp's tolerance: 14). With the fast lean estimate also
  // while reaching, the robot's reaction to the hand meeting the box knocked the box off the table
  // (it fell to the floor, its centre 0.15 m up); with the default, the 0.6 s estimate while the
  // hands reach and close, it is lifted. Settle 1 s, grasp, 8 s.
  for (const bool fast_while_reaching : {false, true}) {
    SceneConfig config;
    config.camera = false;
    config.robot_start = {1.482, 0.340, -0.754};
    config.controller.cascade_fast_lean_estimate_reaching = fast_while_reaching;
    World world(config);
    grasp(world, 8.0);
    const GroundTruth t = world.truth();
    EXPECT_FALSE(t.fallen);
    if (fast_while_reaching) {
      EXPECT_LT(t.box_position_m.z(), 0.3) << "the fast estimate no longer knocks the box off here";
    } else {
      EXPECT_TRUE(picked_up(world));
      EXPECT_GT(t.box_position_m.z(), scene::kBoxCentreHeightM + 0.1);
    }
  }
}

TEST(WorldGrasp, FailsWhenTheBoxIsOutOfReach) {
  // The box 0.20 m farther (its near face about 0.05 m beyond the hands): the hands close on air,
  // the grip check fails, the arms go back to idle and the box never leaves the table.
  World world(at_spot(scene::kGraspOutOfReachM));
  grasp(world, 7.0);
  const GroundTruth t = world.truth();
  EXPECT_FALSE(picked_up(world));
  EXPECT_FALSE(t.box_attached);
  EXPECT_LT(t.box_clear_max_s, 0.1);
  EXPECT_EQ(world.controller().arms().counters().grasps_failed, 1u);
  EXPECT_EQ(world.state().arm, ArmPhase::idle);
  EXPECT_FALSE(t.fallen);
}

TEST(WorldGrasp, ReleasePutsTheBoxBack) {
  World world(at_spot());
  grasp(world, 7.0);
  ASSERT_TRUE(picked_up(world));
  BalancerCommand command;
  command.height_m = world.config().start_height_m;
  command.arm = ArmAction::release;
  world.set_command(command);
  world.step(6'000'000);
  const GroundTruth t = world.truth();
  EXPECT_FALSE(t.box_attached);
  EXPECT_TRUE(t.box_on_support);
  EXPECT_FALSE(world.state().box_grasped);
  EXPECT_EQ(world.state().arm, ArmPhase::idle);
  EXPECT_FALSE(t.fallen);
}

TEST(WorldGrasp, HeavierBoxStillLifted) {
  // 1 kg + 1 kg: the arm servos (30 N m) hold 2 kg at 0.66 m (about 6.5 N m per arm).
  World world(at_spot());
  world.add_box_mass(1.0);
  grasp(world, 8.0);
  EXPECT_TRUE(picked_up(world));
}

SceneConfig carrier_scene(bool dodge) {
  SceneConfig config = at_spot();
  config.box = BoxPlacement::carrier;
  config.carrier.waypoint_count = 1;
  config.carrier.waypoints[0] = config.box_position_m;
  config.carrier.hold_height_m = scene::kBoxCentreHeightM;
  config.carrier.dodge_on_grasp = dodge;
  config.carrier.dodge_delay_s = 0.2;
  config.carrier.dodge_offset_m = {0.3, 0.5};
  return config;
}

TEST(WorldGrasp, TakesTheBoxFromACarrier) {
  // The person holds the box still at the grasp spot and lets go 0.5 s after both hands attach.
  World world(carrier_scene(false));
  grasp(world, 8.0);
  EXPECT_FALSE(world.truth().carrier_holding);
  EXPECT_TRUE(picked_up(world));
}

TEST(WorldGrasp, FailsWhenTheCarrierMovesTheBoxAfterTheCommit) {
  // The paper's failure case: 0.2 s after the grasp starts (the arms are still reaching), the
  // person steps 0.5 m sideways and 0.3 m back, at 0.5 m/s.
  World world(carrier_scene(true));
  grasp(world, 7.0);
  const GroundTruth t = world.truth();
  EXPECT_FALSE(picked_up(world));
  EXPECT_FALSE(t.box_attached);
  EXPECT_TRUE(t.carrier_holding);
  EXPECT_NEAR(t.box_position_m.y(), 0.5, 0.01);
  EXPECT_NEAR(t.box_position_m.x(), world.config().box_position_m.x() + 0.3, 0.01);
  EXPECT_EQ(world.controller().arms().counters().grasps_failed, 1u);
  EXPECT_FALSE(t.fallen);
}

SceneConfig walking_carrier(Eigen::Vector2d from, Eigen::Vector2d to) {
  SceneConfig config;
  config.camera = false;
  config.box = BoxPlacement::carrier;
  config.carrier.waypoint_count = 2;
  config.carrier.waypoints[0] = from;
  config.carrier.waypoints[1] = to;
  config.carrier.dwell_s = 0.0;
  config.carrier.speed_mps = 0.5;
  config.carrier.hold_height_m = scene::kBoxCentreHeightM;
  return config;
}

void stand(World& world, double seconds) {
  BalancerCommand command;
  command.height_m = world.config().start_height_m;
  world.set_command(command);
  for (int i = 0; i < static_cast<int>(seconds / 0.005); ++i) world.step(5000);
}

TEST(WorldCarrier, PersonStopsShortOfTheRobotInsteadOfWalkingThroughIt) {
  // The path ends at the robot itself (the origin); the person stops where the box centre is
  // keep_clear_m (0.55 m) from the axle midpoint, and the robot keeps balancing.
  World world(walking_carrier({2.0, 0.0}, {0.0, 0.0}));
  stand(world, 8.0);
  const GroundTruth t = world.truth();
  const double clear = t.box_position_m.head<2>().norm();
  EXPECT_GT(clear, world.config().carrier.keep_clear_m - 0.02);
  EXPECT_LT(clear, world.config().carrier.keep_clear_m + 0.05);
  EXPECT_TRUE(t.carrier_holding);
  EXPECT_FALSE(t.fallen);

  SceneConfig through = walking_carrier({2.0, 0.0}, {1.0, 0.0});
  through.carrier.keep_clear_m = 0.0;  // the old model: the path is walked whatever is in the way
  World old(through);
  stand(old, 4.0);
  EXPECT_NEAR(old.truth().box_position_m.x(), 1.0, 0.01);
}

TEST(WorldCarrier, PersonTurnsTheTagTowardTheRobot) {
  // The person stands at (2, 1), off the robot's axis: the tag face (the box's -x face) turns to
  // point at the robot at 1 rad/s; with face_robot_radps = 0 it keeps looking along -x.
  const Eigen::Vector2d spot{2.0, 1.0};
  World world(walking_carrier(spot, spot));
  stand(world, 2.0);
  const Eigen::Vector3d normal = -(world.scene_view().box->world_from_box.rotation * Eigen::Vector3d::UnitX());
  const Eigen::Vector2d to_robot = (-world.truth().box_position_m.head<2>()).normalized();
  EXPECT_GT(normal.head<2>().normalized().dot(to_robot), std::cos(0.05));

  SceneConfig fixed = walking_carrier(spot, spot);
  fixed.carrier.face_robot_radps = 0.0;
  World still(fixed);
  stand(still, 2.0);
  const Eigen::Vector3d n = -(still.scene_view().box->world_from_box.rotation * Eigen::Vector3d::UnitX());
  EXPECT_NEAR(n.x(), -1.0, 1e-6);
}

TEST(WorldGrasp, TagIsCentredAtTheGraspSpot) {
  // At the spot, balancing at mid knee range, the tag's centre projects within 10 px of the image
  // centre and its side is fx * 0.16 / 0.45 = 213 px within 5 %.
  SceneConfig config = at_spot();
  config.camera = true;
  World world(config);
  world.step(2'000'000);
  ASSERT_TRUE(world.camera_due());
  const SceneView view = world.scene_view();
  ASSERT_TRUE(view.box.has_value());
  CameraRenderer renderer(config.camera_config);
  const TagCorners corners = renderer.project_tag(world.camera_pose(), *view.box);
  ASSERT_TRUE(corners.in_image);
  EXPECT_NEAR(corners.centre_px.x(), 319.5, 10.0);
  EXPECT_NEAR(corners.centre_px.y(), 239.5, 10.0);
  const double side = (corners.corners_px[1] - corners.corners_px[0]).norm();
  EXPECT_NEAR(side, scene::kGraspTagSizePx, 0.05 * scene::kGraspTagSizePx);
  const CameraFrame frame = world.render();
  EXPECT_EQ(frame.image.cols, 640);
  EXPECT_EQ(frame.image.rows, 480);
  EXPECT_EQ(frame.capture_time_us, 2'000'000);
  EXPECT_FALSE(world.camera_due());
}

}  // namespace
}  // namespace fogbot::sim
