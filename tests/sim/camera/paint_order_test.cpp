// The painter's order (sim/camera/paint_order.hpp): a horizontal plane between two pieces decides by
// the camera's side of it; otherwise farther first; a cycle falls back to the farthest.
#include "sim/camera/paint_order.hpp"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace fogbot::sim::camera_internal {
namespace {

Piece piece(PieceKind kind, double z_min, double z_max, double distance) {
  return Piece{kind, 0, z_min, z_max, distance};
}

// The scene's table top (0.417 to 0.457 m) and the box standing on it (0.457 to 0.757 m), the box
// nearer the camera than the top's centre.
const Piece kTop = piece(PieceKind::kTableTop, 0.417, 0.457, 1.6);
const Piece kBox = piece(PieceKind::kBox, 0.457, 0.757, 1.5);

TEST(PaintOrder, AboveTheTableTheTopGoesFirstBelowItTheBox) {
  // Camera at 0.6 m, above the top's surface: the top can hide nothing of the box, so it goes first.
  EXPECT_TRUE(paint_before(kTop, kBox, 0.6));
  EXPECT_FALSE(paint_before(kBox, kTop, 0.6));
  // Camera at 0.3 m, under the top: the top hides the box's bottom, so the box goes first, even though
  // the box is nearer.
  EXPECT_FALSE(paint_before(kTop, kBox, 0.3));
  EXPECT_TRUE(paint_before(kBox, kTop, 0.3));
}

TEST(PaintOrder, OverlappingHeightsPaintFartherFirst) {
  const Piece near = piece(PieceKind::kPersonTorso, 0.8, 1.4, 2.0);
  const Piece far = piece(PieceKind::kPersonLegs, 0.0, 0.9, 2.5);  // overlaps 0.8..0.9, beyond the 1 cm
  EXPECT_TRUE(paint_before(far, near, 0.5));
  EXPECT_FALSE(paint_before(near, far, 0.5));
}

TEST(PaintOrder, OrdersAHandfulAndBreaksACycleByDistance) {
  // From 0.6 m: the top first (the box must follow it), then the box; a far leg under the top
  // (0 to 0.417 m, camera above it) goes before the top.
  const Piece leg = piece(PieceKind::kTableLeg, 0.0, 0.417, 1.7);
  const std::vector<Piece> ordered = painter_order({kBox, kTop, leg}, 0.6);
  ASSERT_EQ(ordered.size(), 3u);
  EXPECT_EQ(ordered[0].kind, PieceKind::kTableLeg);
  EXPECT_EQ(ordered[1].kind, PieceKind::kTableTop);
  EXPECT_EQ(ordered[2].kind, PieceKind::kBox);
  EXPECT_TRUE(painter_order({}, 0.6).empty());
}

TEST(PaintOrder, ACycleStartsWithTheFarthestPiece) {
  // From 1 m: low (0 to 0.4 m, 1 m away) precedes high (0.5 to 0.9 m, 3 m) by the plane between them;
  // high precedes mid (0.3 to 0.6 m, 2 m) and mid precedes low by distance: a cycle. The farthest,
  // high, goes first; then mid, which nothing left must precede; then low.
  const Piece low = piece(PieceKind::kPersonLegs, 0.0, 0.4, 1.0);
  const Piece high = piece(PieceKind::kPersonHead, 0.5, 0.9, 3.0);
  const Piece mid = piece(PieceKind::kPersonTorso, 0.3, 0.6, 2.0);
  ASSERT_TRUE(paint_before(low, high, 1.0));
  ASSERT_TRUE(paint_before(high, mid, 1.0));
  ASSERT_TRUE(paint_before(mid, low, 1.0));
  const std::vector<Piece> ordered = painter_order({low, mid, high}, 1.0);
  ASSERT_EQ(ordered.size(), 3u);
  EXPECT_EQ(ordered[0].kind, PieceKind::kPersonHead);
  EXPECT_EQ(ordered[1].kind, PieceKind::kPersonTorso);
  EXPECT_EQ(ordered[2].kind, PieceKind::kPersonLegs);
}

TEST(PaintOrder, VerticalExtentOfARotatedCuboid) {
  // Half extents (0.1, 0.2, 0.3) rotated 90 degrees about x: the y half extent becomes vertical, so
  // a centre at z = 1 spans 1 -+ 0.2.
  Pose3 pose;
  pose.rotation = Eigen::AngleAxisd(std::numbers::pi / 2.0, Eigen::Vector3d::UnitX()).toRotationMatrix();
  pose.translation_m = {0.0, 0.0, 1.0};
  double z_min = 0.0, z_max = 0.0;
  vertical_extent(pose, Eigen::Vector3d::Zero(), {0.1, 0.2, 0.3}, z_min, z_max);
  EXPECT_NEAR(z_min, 0.8, 1e-12);
  EXPECT_NEAR(z_max, 1.2, 1e-12);
}

}  // namespace
}  // namespace fogbot::sim::camera_internal
