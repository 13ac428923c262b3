// The mapping of a detection result to the controller's features and to the operators' Detections.
#include "server/detection_mapping.hpp"
#include "server/ibvs/pickup_config.hpp"

#include <gtest/gtest.h>

#include "tests/server/vision/tag_fixture.hpp"

namespace fogbot::server {
namespace {

using vision::testing::detection;
using vision::testing::square_tag;

protocol::ClockSync synced_behind_by(std::int64_t behind_us) {
  // One exchange with no round trip: t1 = t2 = t0 - behind, so the offset is -behind.
  protocol::ClockSync clock;
  clock.add(1'000'000, 1'000'000 - behind_us, 1'000'000 - behind_us, 1'000'000);
  return clock;
}

// The mapping with the default pinhole model and the controller's default edge threshold.
ibvs::Features target_of(const vision::DetectionResult& result, int target_tag_id, const protocol::ClockSync& clock,
                         std::int64_t now_us) {
  return target_features(result, target_tag_id, clock, now_us, ibvs::CameraModel{},
                         ibvs::PickupConfig{}.normal_min_edge_difference);
}

TEST(TargetFeatures, TheTargetTagIsPickedOthersIgnored) {
  const auto result = detection(1, 0, {square_tag(3, 10, 20, 30), square_tag(7, 300, 200, 96)});
  const ibvs::Features f = target_of(result, 7, protocol::ClockSync{}, 5);
  EXPECT_TRUE(f.visible);
  EXPECT_EQ(f.tag_id, 7);
  EXPECT_DOUBLE_EQ(f.centre_x_px, 300);
  EXPECT_DOUBLE_EQ(f.centre_y_px, 200);
  EXPECT_DOUBLE_EQ(f.size_px, 96);
}

TEST(TargetFeatures, TheControllerGetsTheUndistortedGeometryOperatorsTheImagesCorners) {
  auto tag = square_tag(7, 300, 200, 96);
  tag.undistorted = square_tag(7, 305, 198, 101).undistorted;  // where a lens had moved it from
  const auto result = detection(1, 0, {tag});
  const ibvs::Features f = target_of(result, 7, protocol::ClockSync{}, 5);
  EXPECT_DOUBLE_EQ(f.centre_x_px, 305);
  EXPECT_DOUBLE_EQ(f.centre_y_px, 198);
  EXPECT_DOUBLE_EQ(f.size_px, 101);
  const protocol::Detections d = operator_detections(result);
  EXPECT_FLOAT_EQ(d.tags[0].centre_x_px, 300);  // the view shows the image as it is
  EXPECT_FLOAT_EQ(d.tags[0].size_px, 96);
}

TEST(TargetFeatures, AnyTagTakesTheLargestAndAMissingTargetIsNotVisible) {
  const auto result = detection(1, 0, {square_tag(3, 10, 20, 30), square_tag(7, 300, 200, 96)});
  // The larger (nearer) tag wins wherever it stands in the list: 96 px over 30 px.
  EXPECT_EQ(target_of(result, -1, protocol::ClockSync{}, 5).tag_id, 7);
  const auto reversed = detection(1, 0, {square_tag(7, 300, 200, 96), square_tag(3, 10, 20, 30)});
  EXPECT_EQ(target_of(reversed, -1, protocol::ClockSync{}, 5).tag_id, 7);
  // The size compared is the undistorted one (what the controller servos on), not the image's.
  auto near_edge = square_tag(3, 20, 20, 90);
  near_edge.undistorted.size_px = 110;  // a barrel lens shrinks the corner tag in the image
  const auto lens = detection(1, 0, {square_tag(7, 300, 200, 96), near_edge});
  EXPECT_EQ(target_of(lens, -1, protocol::ClockSync{}, 5).tag_id, 3);
  // Equal sizes: the first in the list.
  const auto tie = detection(1, 0, {square_tag(5, 10, 20, 50), square_tag(6, 300, 200, 50)});
  EXPECT_EQ(target_of(tie, -1, protocol::ClockSync{}, 5).tag_id, 5);
  // A named target is taken even when another tag is larger.
  EXPECT_EQ(target_of(result, 3, protocol::ClockSync{}, 5).tag_id, 3);
  const ibvs::Features missing = target_of(result, 9, protocol::ClockSync{}, 5);
  EXPECT_FALSE(missing.visible);
  EXPECT_EQ(missing.tag_id, -1);
  EXPECT_FALSE(target_of(detection(1, 0, {}), -1, protocol::ClockSync{}, 5).visible);
}

TEST(TargetFeatures, TheAngleOffTheNormalComesFromTheUndistortedCorners) {
  // A square in the image: on the normal, no angle to tell.
  EXPECT_FALSE(target_of(detection(1, 0, {square_tag(7, 300, 200, 96)}), 7, protocol::ClockSync{}, 5).off_normal_rad);
  // Its right edge 10 % taller than its left one (the undistorted corners; the image's stay square):
  // seen from the right of the normal, a positive angle.
  auto tag = square_tag(7, 300, 200, 96);
  tag.undistorted.corners_px[1].y += 5;  // bottom-right
  tag.undistorted.corners_px[2].y -= 5;  // top-right
  const ibvs::Features f = target_of(detection(1, 0, {tag}), 7, protocol::ClockSync{}, 5);
  ASSERT_TRUE(f.off_normal_rad);
  EXPECT_GT(*f.off_normal_rad, 0);
}

TEST(TargetFeatures, TheSizeIsTheVerticalEdgesMean) {
  // A tag seen off its normal: horizontal edges shrunk to 80 px, vertical edges 92 and 100 px. The
  // size is the vertical edges' mean, 96 px, not the four edges' 88 px (ibvs::size_from_corners).
  auto tag = square_tag(7, 300, 200, 96);
  tag.undistorted.corners_px = {cv::Point2f(260, 246), cv::Point2f(340, 250), cv::Point2f(340, 150),
                                cv::Point2f(260, 154)};
  tag.undistorted.size_px = 88;
  const ibvs::Features f = target_of(detection(1, 0, {tag}), 7, protocol::ClockSync{}, 5);
  EXPECT_NEAR(f.size_px, 96, 1e-4);
}

TEST(TargetFeatures, CaptureTimeIsOnTheServersClockWhenSyncedElseNow) {
  // The robot's clock is 300 ms behind: captured at 2.0 s robot time is 2.3 s server time.
  const auto result = detection(1, 2'000'000, {square_tag(7, 300, 200, 96)});
  EXPECT_EQ(target_of(result, 7, synced_behind_by(300'000), 9'000'000).capture_us, 2'300'000);
  EXPECT_EQ(target_of(result, 7, protocol::ClockSync{}, 9'000'000).capture_us, 9'000'000);
}

TEST(OperatorDetections, EveryFieldAndAtMostEightTags) {
  vision::DetectionResult result = detection(17, 123, {});
  for (int id = 0; id < 10; ++id) result.tags.push_back(square_tag(id, 10.0f * static_cast<float>(id), 50, 20));
  const protocol::Detections d = operator_detections(result);
  EXPECT_EQ(d.frame_id, 17u);
  EXPECT_EQ(d.capture_time_us, 123);  // the robot's clock, as stamped
  EXPECT_EQ(d.width_px, 640);
  EXPECT_EQ(d.height_px, 480);
  EXPECT_FLOAT_EQ(d.detect_ms, 12.5f);  // the result's total time
  ASSERT_EQ(d.count, protocol::kMaxTagsPerFrame);
  // Tag 2: centre (20, 50), size 20: corners (10, 60) (30, 60) (30, 40) (10, 40) as x0 y0 ... x3 y3.
  const protocol::TagObservation& t = d.tags[2];
  EXPECT_EQ(t.id, 2);
  EXPECT_EQ(t.corners_px, (std::array<float, 8>{10, 60, 30, 60, 30, 40, 10, 40}));
  EXPECT_FLOAT_EQ(t.centre_x_px, 20);
  EXPECT_FLOAT_EQ(t.centre_y_px, 50);
  EXPECT_FLOAT_EQ(t.size_px, 20);
  EXPECT_FLOAT_EQ(t.decision_margin, 50);
}

}  // namespace
}  // namespace fogbot::server
