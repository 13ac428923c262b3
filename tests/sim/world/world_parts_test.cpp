// World's parts (sim/world/) on their own: the box's support timer, the slope's gravity, pushes, the
// grasp aid, the box's sleep, the carrier letting go, and the camera's mount.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "sim/scene_geometry.hpp"
#include "sim/world/carried_box.hpp"
#include "sim/world/contacts.hpp"
#include "sim/world/faults.hpp"
#include "sim/world/grasp_aid.hpp"
#include "sim/world/ground_truth.hpp"
#include "sim/world/ode_scene.hpp"
#include "sim/world/renderer_views.hpp"

namespace fogbot::sim::world_internal {
namespace {

/// The default scene's robot, `robot_x_m` along x, and its box on the table.
struct Scene {
  explicit Scene(double robot_x_m, BoxPlacement box = BoxPlacement::table) : ode(6) {
    config.robot_start = {robot_x_m, 0.0, 0.0};
    config.box = box;
    ode.set_gravity(gravity_on_slope(0.0));
    start = build_robot(ode, config);
    if (box == BoxPlacement::carrier) {
      carried.emplace(config.carrier, config.seed, config.box_yaw_rad);
      build_box(ode, config, carried->start_position_m());
    } else if (box != BoxPlacement::none) {
      build_box(ode, config, std::nullopt);
    }
  }
  SceneConfig config;
  OdeScene ode;
  StartPose start;
  std::optional<CarriedBox> carried;
};

TEST(BoxSupportTimer, CountsTheLongestTimeClear) {
  // Clear for 3 steps of 1 ms, back on the support, clear for 1: clear 1 ms, longest 3 ms.
  BoxSupportTimer timer;
  EXPECT_TRUE(timer.on_support());
  for (int i = 0; i < 3; ++i) timer.update(false, 1e-3);
  EXPECT_NEAR(timer.clear_s(), 3e-3, 1e-15);
  timer.update(true, 1e-3);
  EXPECT_EQ(timer.clear_s(), 0.0);
  timer.update(false, 1e-3);
  EXPECT_FALSE(timer.on_support());
  EXPECT_NEAR(timer.clear_s(), 1e-3, 1e-15);
  EXPECT_NEAR(timer.clear_max_s(), 3e-3, 1e-15);
}

TEST(Faults, SlopeTiltsGravityTowardsMinusX) {
  // 0.1 rad: (-9.81 sin 0.1, 0, -9.81 cos 0.1) = (-0.979, 0, -9.761) m/s^2, still 9.81 long.
  const Eigen::Vector3d g = gravity_on_slope(0.1);
  EXPECT_NEAR(g.x(), -0.97937, 1e-5);
  EXPECT_NEAR(g.z(), -9.76100, 1e-5);
  EXPECT_NEAR(g.norm(), 9.81, 1e-12);
}

TEST(Faults, PushesAreImpulsesOver10Ms) {
  // 2 N s over 10 ms is 200 N, from the push's step to 10 ms later; a NaN impulse is refused.
  Scene scene(0.0, BoxPlacement::none);
  RandomPushConfig config;  // random pushes off
  Pushes pushes(config);
  std::mt19937_64 rng(1);
  pushes.start(0, rng);
  EXPECT_FALSE(pushes.push({std::nan(""), 0.0, 0.0}, 0));
  EXPECT_TRUE(pushes.push({2.0, 0.0, 0.0}, 0));
  EXPECT_FALSE(pushes.before_step(scene.ode, 0, rng));  // not a random one
  EXPECT_NEAR(dBodyGetForce(scene.ode.chassis)[0], 200.0, 1e-9);
  dBodySetForce(scene.ode.chassis, 0.0, 0.0, 0.0);
  pushes.before_step(scene.ode, 10'000, rng);
  EXPECT_EQ(dBodyGetForce(scene.ode.chassis)[0], 0.0);
}

TEST(Faults, RandomPushesComeAtTheirIntervals) {
  // Every 1 s exactly (min = max): the first at 1 s, the next at 2 s.
  Scene scene(0.0, BoxPlacement::none);
  RandomPushConfig config;
  config.enabled = true;
  config.min_interval_s = config.max_interval_s = 1.0;
  Pushes pushes(config);
  std::mt19937_64 rng(1);
  pushes.start(0, rng);
  EXPECT_FALSE(pushes.before_step(scene.ode, 999'000, rng));
  EXPECT_TRUE(pushes.before_step(scene.ode, 1'000'000, rng));
  EXPECT_FALSE(pushes.before_step(scene.ode, 1'999'000, rng));
  EXPECT_TRUE(pushes.before_step(scene.ode, 2'000'000, rng));
}

TEST(Faults, AddedBoxMassKeepsACarriedBoxKinematic) {
  Scene scene(0.0, BoxPlacement::carrier);
  add_box_mass(scene.ode, 0.5, scene.config.box_size_m);
  EXPECT_EQ(scene.ode.box_mass_kg, 1.5);
  EXPECT_NE(dBodyIsKinematic(scene.ode.box), 0);
}

TEST(GraspAid, AttachesWhenBothHandsTouchAndSqueezeAndLetsGoWhenOneOpens) {
  Scene scene(scene::kBoxStartXM - scene::kGraspStandoffM);
  GraspAid aid;
  ActuatorCommand targets;
  // The arms stand at the idle yaw of 0.15 rad: a target of 0.0 squeezes (more than 0.005 inside).
  targets.arm_targets = {ArmAngles{0.0, 0.0}, ArmAngles{0.0, 0.0}};
  EXPECT_EQ(aid.update(scene.ode, targets, {true, false}, 1000), GraspEvent::none);
  EXPECT_FALSE(aid.attached());
  ActuatorCommand loose = targets;
  loose.arm_targets[1].yaw_rad = 0.15;  // at the measured yaw: not squeezing
  EXPECT_EQ(aid.update(scene.ode, loose, {true, true}, 1000), GraspEvent::none);
  EXPECT_EQ(aid.update(scene.ode, targets, {true, true}, 2000), GraspEvent::attached);
  EXPECT_TRUE(aid.attached());
  EXPECT_EQ(aid.attach_time_us(), 2000);
  EXPECT_EQ(aid.update(scene.ode, targets, {false, false}, 3000), GraspEvent::none);  // touch not needed now
  ActuatorCommand open = targets;
  open.arm_targets[0].yaw_rad = 0.2;  // 0.05 outside the measured 0.15 (> 0.01): opening
  EXPECT_EQ(aid.update(scene.ode, open, {true, true}, 4000), GraspEvent::detached);
  EXPECT_FALSE(aid.attached());
  EXPECT_EQ(aid.attach_time_us(), -1);
}

TEST(Contacts, TheBoxSleepsUntilTheRobotComesNear) {
  // Robot 2 m away: the chassis surface is 2.0 - 0.3 = 1.7 m from the box, beyond 0.45 m, and the box
  // stays asleep (disabled) and counts as on its support. At the grasp spot (0.70 m: 0.40 m) it wakes.
  Scene far(0.0);
  Contacts far_contacts(1.0, true);
  ContactFlags flags = far_contacts.collide(far.ode, far.config.controller.model.arm_length_m, false, false, 200'000);
  EXPECT_TRUE(flags.box_on_support);
  EXPECT_EQ(dBodyIsEnabled(far.ode.box), 0);
  EXPECT_FALSE(flags.chassis_on_floor);
  dJointGroupEmpty(far.ode.contacts);

  Scene near(scene::kBoxStartXM - scene::kGraspStandoffM);
  Contacts near_contacts(1.0, true);
  flags = near_contacts.collide(near.ode, near.config.controller.model.arm_length_m, false, false, 200'000);
  EXPECT_NE(dBodyIsEnabled(near.ode.box), 0);
  EXPECT_EQ(flags.hand_on_box, (std::array<bool, 2>{false, false}));  // the hands are raised
}

TEST(CarriedBox, LetsGoAfterTheHandsHeldTheBoxLongEnough) {
  // release_after_attach_s = 0.5: attached at 1.0 s, still held at 1.499 s, let go at 1.5 s.
  Scene scene(0.0, BoxPlacement::carrier);
  CarriedBox& carried = *scene.carried;
  EXPECT_EQ(dBodyIsKinematic(scene.ode.box), 1);
  carried.before_step(scene.ode, 1'000'000, -1);
  EXPECT_TRUE(carried.holding());
  carried.before_step(scene.ode, 1'499'000, 1'000'000);
  EXPECT_TRUE(carried.holding());
  carried.before_step(scene.ode, 1'500'000, 1'000'000);
  EXPECT_FALSE(carried.holding());
  EXPECT_EQ(dBodyIsKinematic(scene.ode.box), 0);
}

TEST(RendererViews, CameraSitsOnTheChassisFrontLookingForward) {
  // Camera = chassis centre + R (0.10, 0, 0.05); its optical axis (camera +z) is the chassis's +x.
  Scene scene(0.0);
  const RobotModel& model = scene.config.controller.model;
  const Pose3 camera = camera_pose(scene.ode, model);
  const dReal* chassis = dBodyGetPosition(scene.ode.chassis);
  const dReal* r = dBodyGetRotation(scene.ode.chassis);
  const Eigen::Vector3d forward(r[0], r[4], r[8]);
  const Eigen::Vector3d up(r[2], r[6], r[10]);
  const Eigen::Vector3d expected =
      Eigen::Vector3d(chassis[0], chassis[1], chassis[2]) + model.camera_x_m * forward + model.camera_z_m * up;
  EXPECT_LT((camera.translation_m - expected).norm(), 1e-12);
  EXPECT_LT((camera.rotation.col(2) - forward).norm(), 1e-12);
  const SceneView view = scene_view(scene.ode, scene.config, nullptr);
  ASSERT_TRUE(view.box && view.table);
  EXPECT_FALSE(view.person);
  // The table top: 0.457 m high, centred 0.40 - 0.15 - 0.05 = 0.20 m behind the box centre.
  EXPECT_NEAR(view.table->size_m.z(), scene::kTableHeightM, 1e-12);
  EXPECT_NEAR(view.table->world_from_table.translation_m.x(), scene::kBoxStartXM + 0.20, 1e-12);
}

}  // namespace
}  // namespace fogbot::sim::world_internal
