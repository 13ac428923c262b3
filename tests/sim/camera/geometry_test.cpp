// Internal polygon clipping of the renderer, by hand arithmetic.
#include <gtest/gtest.h>

#include "sim/camera/geometry.hpp"

namespace fogbot::sim::camera_internal {
namespace {

Polygon3 square_across_near_plane() {
  // A unit square in the plane x = 0, z from 0 to 2 (half behind a near plane at z = 1).
  Polygon3 square;
  square.push({0.0, -0.5, 0.0});
  square.push({0.0, 0.5, 0.0});
  square.push({0.0, 0.5, 2.0});
  square.push({0.0, -0.5, 2.0});
  return square;
}

TEST(Geometry, ClipNearKeepsThePartBeyondThePlane) {
  const Polygon3 clipped = clip_near(square_across_near_plane(), 1.0);
  // Two original vertices at z = 2 plus two intersections at z = 1: four vertices, all z >= 1.
  ASSERT_EQ(clipped.count, 4);
  for (int i = 0; i < clipped.count; ++i) {
    EXPECT_GE(clipped[i].z(), 1.0 - 1e-12);
  }
  EXPECT_TRUE(clipped[0].isApprox(Eigen::Vector3d(0.0, 0.5, 1.0)));  // edge (0.5, 0) -> (0.5, 2) at z = 1
}

TEST(Geometry, ClipNearOfAPolygonBehindIsEmpty) {
  Polygon3 behind;
  behind.push({0, 0, -1});
  behind.push({1, 0, -1});
  behind.push({1, 1, -2});
  EXPECT_TRUE(clip_near(behind, 0.02).empty());
}

TEST(Geometry, ClipRectCutsATriangle) {
  Polygon2 triangle;
  triangle.push({-10.0, 0.0});
  triangle.push({10.0, 0.0});
  triangle.push({0.0, 10.0});
  // Inside [0, 20] x [0, 20] only the right half remains: (0, 0), (10, 0), (0, 10).
  const Polygon2 clipped = clip_rect(triangle, 0.0, 0.0, 20.0, 20.0);
  ASSERT_EQ(clipped.count, 3);
  EXPECT_TRUE(clipped[0].isApprox(Eigen::Vector2d(0.0, 0.0)) || clipped[1].isApprox(Eigen::Vector2d(0.0, 0.0)) ||
              clipped[2].isApprox(Eigen::Vector2d(0.0, 0.0)));
}

TEST(Geometry, ToScreenProjectsAndBoundsCoordinates) {
  const CameraIntrinsics k;
  // The square clipped at z = 0.02 projects to x = 319.5 and y = 600 * 0.5 / 0.02 = 15000 px away;
  // the guard band keeps every vertex within 8 px of the image.
  const Polygon2 screen = to_screen(k, square_across_near_plane(), 0.02);
  for (int i = 0; i < screen.count; ++i) {
    EXPECT_GE(screen[i].y(), -8.0);
    EXPECT_LE(screen[i].y(), 479.0 + 8.0);
  }
}

TEST(Geometry, CoveringRectIsClippedToTheImage) {
  Polygon2 quad;
  quad.push({-5.2, 10.4});
  quad.push({20.6, 10.4});
  quad.push({20.6, 30.0});
  quad.push({-5.2, 30.0});
  // x from floor(-5.2) - 1 = -7 to ceil(20.6) + 1 + 1 = 23, clipped to 0: [0, 23) x [9, 32).
  const cv::Rect rect = covering_rect(quad, cv::Size(640, 480), 1);
  EXPECT_EQ(rect, cv::Rect(0, 9, 23, 23));
}

}  // namespace
}  // namespace fogbot::sim::camera_internal
