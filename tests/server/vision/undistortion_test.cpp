// The server's undistortion of tag corners (CornerUndistortion) on frames the simulated camera renders
// through a webcam's barrel lens: the undistorted corners land on the pinhole truth, in the pipeline
// and on plain detections alike; without a model the geometry is the raw one.
#include "server/vision/corner_undistortion.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "common/camera_model.hpp"
#include "server/vision/frame_pipeline.hpp"
#include "sim/camera/camera_realism.hpp"
#include "tests/server/vision/vision_scene.hpp"

namespace fogbot::server::vision {
namespace {

sim::CameraConfig webcam() { return sim::with_camera_effect(sim::CameraConfig{}, sim::CameraEffect::distortion); }

double worst_corner_px(const std::array<cv::Point2f, 4>& a, const std::array<cv::Point2f, 4>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < 4; ++i) worst = std::max(worst, static_cast<double>(std::hypot(a[i].x - b[i].x, a[i].y - b[i].y)));
  return worst;
}

TEST(CornerUndistortion, UndistortedCornersLieOnThePinholeTruthAcrossTheImage) {
  testing::Scene scene(webcam());
  FramePipeline pipeline(DetectorConfig{});
  pipeline.set_camera(scene.config().intrinsics);
  // Near the centre, and near each corner of the image where the lens moves the tag most.
  const testing::TagPlacement placements[] = {
      {1.2, 0.0, 0.0, 0, 7, 0.16},  {1.2, 0.40, 0.25, 10, 7, 0.16}, {1.2, -0.40, 0.25, -10, 7, 0.16},
      {1.2, 0.40, -0.25, 0, 7, 0.16}, {1.2, -0.40, -0.25, 0, 7, 0.16},
  };
  std::uint32_t frame = 0;
  for (const auto& placement : placements) {
    const testing::RenderedTag rendered = scene.render(placement);
    ASSERT_TRUE(rendered.visible);
    pipeline.reset_tracking();
    const DetectionResult result = pipeline.process_gray(frame++, 0, rendered.gray);
    ASSERT_EQ(result.tags.size(), 1u) << placement.lateral_m;
    const TagDetection& tag = result.tags[0];
    const double raw_error = worst_corner_px(tag.corners_px, rendered.truth_px);
    const double undistorted_error = worst_corner_px(tag.undistorted.corners_px, rendered.truth_px);
    EXPECT_LT(undistorted_error, 0.6) << placement.lateral_m << " " << placement.vertical_m;
    if (placement.lateral_m != 0) {
      EXPECT_GT(raw_error, 4.0);  // the lens moved the corners
    }
    // The centre where the diagonals cross, on the truth's centre; the size the mean edge.
    EXPECT_NEAR(tag.undistorted.centre_px.x, rendered.truth_centre_px.x, 0.5);
    EXPECT_NEAR(tag.undistorted.centre_px.y, rendered.truth_centre_px.y, 0.5);
    EXPECT_NEAR(tag.undistorted.size_px, pinhole_geometry(rendered.truth_px).size_px, 0.5);
  }
}

TEST(CornerUndistortion, WithoutDistortionTheGeometryIsTheRawOneAndBadModelsAreRefused) {
  TagDetection tag;
  tag.corners_px = {cv::Point2f(10, 20), cv::Point2f(30, 20), cv::Point2f(30, 0), cv::Point2f(10, 0)};
  tag.centre_px = {20, 10};
  tag.size_px = 20;
  std::vector<TagDetection> tags{tag};
  CornerUndistortion{}.apply(tags);
  EXPECT_EQ(tags[0].undistorted.centre_px, cv::Point2f(20, 10));
  EXPECT_EQ(tags[0].undistorted.size_px, 20);
  // A square's diagonals cross at its centre: (10,20)-(30,0) and (30,20)-(10,0) at (20, 10).
  const UndistortedTag g = pinhole_geometry(tag.corners_px);
  EXPECT_NEAR(g.centre_px.x, 20, 1e-5);
  EXPECT_NEAR(g.centre_px.y, 10, 1e-5);
  EXPECT_NEAR(g.size_px, 20, 1e-5);
  camera::CameraModel bad;
  bad.k1 = -2;  // folds
  EXPECT_THROW(CornerUndistortion{bad}, std::invalid_argument);
  FramePipeline pipeline(DetectorConfig{});
  EXPECT_THROW(pipeline.set_camera(bad), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::server::vision
