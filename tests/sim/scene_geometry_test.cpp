// The scene's dimensions (sim/scene_geometry.hpp): the derived values hold their stated arithmetic,
// and the world's, the renderer's and the controller's defaults are the scene's.
#include <gtest/gtest.h>

#include "sim/scene_config.hpp"
#include "sim/scene_geometry.hpp"

namespace fogbot::sim {
namespace {

TEST(SceneGeometry, GraspSpotArithmetic) {
  const RobotModel model;
  // Mid knee range: (0.65 + 2.65) / 2 = 1.65 rad; hip-to-axle 2 * 0.25 * cos(1.65 / 2) = 0.339278 m.
  EXPECT_NEAR(scene::kGraspKneeRad, 0.5 * (model.knee_min_rad + model.knee_max_rad), 1e-12);
  EXPECT_NEAR(scene::kGraspHeightM, model.leg_height_m(scene::kGraspKneeRad), 1e-6);
  // Camera 0.10 m ahead of the axle + 0.45 m to the tag + half the 0.30 m box = 0.70 m.
  EXPECT_DOUBLE_EQ(scene::kCameraForwardM, model.camera_x_m);
  EXPECT_NEAR(scene::kGraspStandoffM, 0.70, 1e-12);
  // 600 px * 0.16 m / 0.45 m = 213.33 px; table top 0.607 - 0.15 = 0.457 m.
  EXPECT_NEAR(scene::kGraspTagSizePx, 213.333, 1e-3);
  EXPECT_NEAR(scene::kTableHeightM, 0.457, 1e-12);
  // Pixel centres: a 640 x 480 image spans [-0.5, 639.5] x [-0.5, 479.5], centred at (319.5, 239.5).
  EXPECT_EQ(scene::kPrincipalXPx, 319.5);
  EXPECT_EQ(scene::kPrincipalYPx, 239.5);
}

TEST(SceneGeometry, DefaultsAreTheScenes) {
  const SceneConfig config;
  EXPECT_EQ(config.start_height_m, scene::kGraspHeightM);
  EXPECT_EQ(config.box_position_m.x(), scene::kBoxStartXM);
  EXPECT_EQ(config.box_height_m, scene::kBoxCentreHeightM);
  EXPECT_EQ(config.box_mass_kg, scene::kBoxMassKg);
  EXPECT_EQ(config.box_size_m, scene::kBoxSizeM);
  EXPECT_EQ(config.tag_id, scene::kTagId);
  EXPECT_EQ(config.tag_size_m, scene::kTagSizeM);
  EXPECT_EQ(config.camera_rate_hz, scene::kCameraRateHz);
  EXPECT_EQ(config.controller.payload_kg, scene::kBoxMassKg);
  const CameraIntrinsics& k = config.camera_config.intrinsics;
  EXPECT_EQ(k.width_px, scene::kImageWidthPx);
  EXPECT_EQ(k.height_px, scene::kImageHeightPx);
  EXPECT_EQ(k.fx_px, scene::kFocalPx);
  EXPECT_EQ(k.fy_px, scene::kFocalPx);
  EXPECT_EQ(k.cx_px, scene::kPrincipalXPx);
  EXPECT_EQ(k.cy_px, scene::kPrincipalYPx);
  const BoxView box;
  EXPECT_EQ(box.size_m, Eigen::Vector3d::Constant(scene::kBoxSizeM));
  EXPECT_EQ(box.tag_size_m, scene::kTagSizeM);
  const TableView table;
  EXPECT_EQ(table.size_m.x(), scene::kTableLengthM);
  EXPECT_EQ(table.size_m.y(), scene::kTableWidthM);
  EXPECT_EQ(table.top_thickness_m, scene::kTableTopThicknessM);
}

}  // namespace
}  // namespace fogbot::sim
