// The whole-system scenes (sim/lowlevel/scenes.hpp) that add to the pickup scene: the second, fixed
// tagged box of "two_boxes" and the start poses of "anywhere".
#include "sim/lowlevel/scenes.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "sim/scene_geometry.hpp"

namespace fogbot::sim {
namespace {

constexpr int64_t kTickUs = 5000;

TEST(TwoBoxesScene, BothTagsAreInViewTheFixedOneLarger) {
  SceneConfig config = make_scene("two_boxes", 0);
  config.camera = false;
  World world(config);
  const SceneView view = world.scene_view();
  ASSERT_TRUE(view.box && view.table && view.second_box && view.second_table);
  EXPECT_EQ(view.box->tag_id, 0);
  EXPECT_EQ(view.second_box->tag_id, 1);
  EXPECT_TRUE(world.truth().second_box_present);
  EXPECT_DOUBLE_EQ(world.truth().second_box_position_m.y(), 0.55);
  // Both tags project inside the 640 x 480 image from the start; tag 1 (1.55 m away against 2.08 m)
  // is the larger: 600 * 0.16 / 1.45 = 66 px deep against 600 * 0.16 / 2.05 = 47 px, about.
  const CameraRenderer renderer(config.camera_config);
  const TagCorners liftable = renderer.project_tag(world.camera_pose(), *view.box);
  const TagCorners fixed = renderer.project_tag(world.camera_pose(), *view.second_box);
  EXPECT_TRUE(liftable.in_image);
  EXPECT_TRUE(fixed.in_image);
  const auto side = [](const TagCorners& t) { return (t.corners_px[1] - t.corners_px[0]).norm(); };
  EXPECT_GT(side(fixed), 1.2 * side(liftable));
  EXPECT_LT(fixed.centre_px.x(), 319.5);     // on the left (y > 0)
  EXPECT_GT(liftable.centre_px.x(), 319.5);  // on the right
}

TEST(TwoBoxesScene, TheFixedBoxAndItsTableAreSolidAndStayPut) {
  // The robot 1.2 m in front of the fixed box, driving at it at 0.3 m/s for 6 s (1.8 m of set-point):
  // its table's near edge (0.2 m before the box's centre) stops the chassis, and the box stays.
  SceneConfig config = make_scene("two_boxes", 0);
  config.camera = false;
  config.robot_start = Pose2{0.4, 0.55, 0.0};
  World world(config);
  BalancerCommand command;
  command.linear_mps = 0.3;
  world.set_command(command);
  for (int i = 0; i < 1200; ++i) world.step(kTickUs);
  const GroundTruth truth = world.truth();
  EXPECT_LT(truth.chassis_position_m.x(), 1.6 - 0.2);
  EXPECT_DOUBLE_EQ(truth.second_box_position_m.x(), 1.6);
  EXPECT_FALSE(truth.box_attached);
}

TEST(TwoBoxesScene, BadSecondBoxesAreRefused) {
  SceneConfig config = make_scene("two_boxes", 0);
  config.camera = false;
  config.second_box->tag_id = config.tag_id;  // the same tag on both boxes
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = make_scene("two_boxes", 0);
  config.second_box->tag_id = 587;
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = make_scene("two_boxes", 0);
  config.second_box->position_m = config.box_position_m + Eigen::Vector2d(0.5, 0.5);  // tables overlap
  EXPECT_THROW(World{config}, std::invalid_argument);
  config = make_scene("two_boxes", 0);
  config.second_box->yaw_rad = std::nan("");
  EXPECT_THROW(World{config}, std::invalid_argument);
}

TEST(AnywhereScene, StartPosesCoverTheDrawnRanges) {
  // 300 seeds: 0.6 to 5 m from the tag's centre, within 50 degrees of its normal, any heading; the
  // draws reach near each end of every range.
  double min_d = 10, max_d = 0, max_off = 0, min_b = 0, max_b = 0;
  for (std::uint64_t seed = 1; seed <= 300; ++seed) {
    const SceneConfig config = make_scene("anywhere", seed);
    const double tag_x = config.box_position_m.x() - scene::kBoxSizeM / 2.0;
    const double dx = tag_x - config.robot_start.x_m;
    const double dy = config.box_position_m.y() - config.robot_start.y_m;
    const double d = std::hypot(dx, dy);
    const double off = std::atan2(dy, dx) * 180.0 / M_PI;
    const double bearing = std::remainder(config.robot_start.yaw_rad - std::atan2(dy, dx), 2 * M_PI) * 180.0 / M_PI;
    min_d = std::min(min_d, d);
    max_d = std::max(max_d, d);
    max_off = std::max(max_off, std::abs(off));
    min_b = std::min(min_b, bearing);
    max_b = std::max(max_b, bearing);
    ASSERT_GE(d, 0.6 - 1e-9);
    ASSERT_LE(d, 5.0 + 1e-9);
    ASSERT_LE(std::abs(off), 50.0 + 1e-9);
  }
  EXPECT_LT(min_d, 0.8);
  EXPECT_GT(max_d, 4.8);
  EXPECT_GT(max_off, 45.0);
  EXPECT_LT(min_b, -170.0);
  EXPECT_GT(max_b, 170.0);
  // Seed 0: 2 m straight ahead of the tag, facing it.
  const SceneConfig nominal = make_scene("anywhere", 0);
  EXPECT_NEAR(nominal.robot_start.x_m, scene::kBoxStartXM - scene::kBoxSizeM / 2.0 - 2.0, 1e-12);
  EXPECT_NEAR(nominal.robot_start.y_m, 0.0, 1e-12);
  EXPECT_NEAR(nominal.robot_start.yaw_rad, 0.0, 1e-12);
  // A start as near as 0.6 m at 50 degrees off the normal is clear of the table (the world builds
  // and the robot stands).
  SceneConfig near = nominal;
  near.camera = false;
  near.robot_start = anywhere_start(near.box_position_m, StartDraw{0.6, 50.0, 180.0});
  World world(near);
  world.set_command(BalancerCommand{});
  for (int i = 0; i < 400; ++i) world.step(kTickUs);
  EXPECT_FALSE(world.truth().fallen);
}

}  // namespace
}  // namespace fogbot::sim
