// Frame properties: determinism, clipping, occlusion order, exposure, blur, noise, bad scene input.
#include <cmath>
#include <limits>
#include <numbers>

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include "sim/camera/renderer.hpp"

namespace fogbot::sim {
namespace {

CameraConfig noiseless() {
  CameraConfig config;
  config.noise_sigma = 0.0;
  return config;
}

Pose3 camera_at(double x, double y, double z) {
  Pose3 pose;
  pose.rotation = forward_left_up_from_optical();
  pose.translation_m = Eigen::Vector3d(x, y, z);
  return pose;
}

// Camera looking along +x with an extra pitch (positive = looking down) about its own x axis.
Pose3 camera_pitched_down(double x, double y, double z, double pitch_down_rad) {
  Pose3 pose = camera_at(x, y, z);
  pose.rotation = pose.rotation * Eigen::AngleAxisd(-pitch_down_rad, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return pose;
}

BoxView box_at(double x, double y, double z) {
  BoxView box;
  box.size_m = Eigen::Vector3d(0.3, 0.3, 0.3);
  box.world_from_box.translation_m = Eigen::Vector3d(x, y, z);
  box.tag_id = 5;
  return box;
}

SceneView scene_with(const BoxView& box) {
  SceneView scene;
  scene.box = box;
  return scene;
}

/// The grey level at a projected point; -1 (never a grey level) when the point is outside the image,
/// so that a comparison on it fails loudly instead of reading out of bounds.
int pixel(const cv::Mat& image, const Eigen::Vector2d& point) {
  const int row = static_cast<int>(std::lround(point.y()));
  const int col = static_cast<int>(std::lround(point.x()));
  if (!(row >= 0 && row < image.rows && col >= 0 && col < image.cols)) {
    ADD_FAILURE() << "point (" << point.x() << ", " << point.y() << ") is outside the image";
    return -1;
  }
  return image.at<uint8_t>(row, col);
}

TEST(Renderer, GreyFrameOfConfiguredSize) {
  CameraRenderer renderer(CameraConfig{});
  const cv::Mat frame = renderer.render(camera_at(0, 0, 0.5), scene_with(box_at(2, 0, 0.5)));
  EXPECT_EQ(frame.type(), CV_8UC1);
  EXPECT_EQ(frame.cols, 640);
  EXPECT_EQ(frame.rows, 480);
  EXPECT_EQ(renderer.counters().frames, 1U);
}

TEST(Renderer, SameSeedSameFramesOtherSeedOtherNoise) {
  CameraConfig config;
  config.seed = 42;
  CameraRenderer first(config);
  CameraRenderer second(config);
  config.seed = 43;
  CameraRenderer third(config);
  const SceneView scene = scene_with(box_at(2, 0.1, 0.5));
  const Pose3 camera = camera_at(0, 0, 0.5);
  for (int frame = 0; frame < 3; ++frame) {
    const cv::Mat a = first.render(camera, scene);
    const cv::Mat b = second.render(camera, scene);
    const cv::Mat c = third.render(camera, scene);
    EXPECT_EQ(cv::norm(a, b, cv::NORM_INF), 0.0) << frame;  // bit-identical
    EXPECT_GT(cv::norm(a, c, cv::NORM_L1), 0.0) << frame;    // the noise differs
  }
}

TEST(Renderer, NoiseHasTheConfiguredSigma) {
  CameraConfig config;
  config.noise_sigma = 4.0;
  CameraRenderer noisy(config);
  CameraRenderer clean(noiseless());
  const Pose3 camera = camera_at(0, 0, 0.5);
  cv::Mat difference;
  cv::subtract(noisy.render(camera, {}), clean.render(camera, {}), difference, cv::noArray(), CV_32F);
  cv::Scalar mean;
  cv::Scalar stddev;
  cv::meanStdDev(difference, mean, stddev);
  // Mid-grey walls and floor never saturate, so the difference is the noise itself: N(0, 4) rounded.
  EXPECT_NEAR(mean[0], 0.0, 0.3);
  EXPECT_NEAR(stddev[0], 4.0, 0.4);
}

TEST(Renderer, CaptureStampsTimeAndSequence) {
  CameraRenderer renderer(CameraConfig{});
  const CameraFrame first = renderer.capture(1'000'000, camera_at(0, 0, 0.5), {});
  const CameraFrame second = renderer.capture(1'066'667, camera_at(0, 0, 0.5), {});
  EXPECT_EQ(first.capture_time_us, 1'000'000);
  EXPECT_EQ(second.capture_time_us, 1'066'667);
  EXPECT_EQ(first.sequence, 0U);
  EXPECT_EQ(second.sequence, 1U);
  EXPECT_FALSE(second.image.empty());
}

TEST(Renderer, RenderIntoReusesTheBuffer) {
  CameraRenderer renderer(CameraConfig{});
  cv::Mat image;
  renderer.render_into(image, camera_at(0, 0, 0.5), {});
  const uint8_t* data = image.data;
  renderer.render_into(image, camera_at(0, 0, 0.5), scene_with(box_at(2, 0, 0.5)));
  EXPECT_EQ(image.data, data);
}

TEST(Renderer, ColourFramesAreBgr) {
  CameraConfig config = noiseless();
  config.color = true;
  CameraRenderer renderer(config);
  SceneView scene;
  PersonView person;
  person.world_from_person.translation_m = Eigen::Vector3d(3.0, 0.0, 0.0);
  scene.person = person;
  const cv::Mat frame = renderer.render(camera_at(0, 0, 1.1), scene);
  ASSERT_EQ(frame.type(), CV_8UC3);
  // The shirt (BGR reflectance 0.62, 0.34, 0.18) at the optical axis, 1.1 m up, is bluer than red.
  const cv::Vec3b shirt = frame.at<cv::Vec3b>(240, 320);
  EXPECT_GT(shirt[0], shirt[2] + 40);
}

TEST(Renderer, TagPixelsAreDarkInkAndWhitePaper) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_at(0, 0, 0.5);
  const BoxView box = box_at(1.0, 0.0, 0.5);
  const cv::Mat frame = renderer.render(camera, scene_with(box));
  const TagCorners corners = renderer.project_tag(camera, box);
  // The black border cell (0.02 m wide) starts at each corner and runs inwards: a point 1/4 cell
  // inside the top-left corner is ink; 1/2 cell outside it, on the white border, is paper.
  const Eigen::Vector2d inward = (corners.centre_px - corners.corners_px[3]).normalized();
  const double cell_px = 600.0 * 0.02 / 0.85;  // the tag face is at depth 1.0 - 0.15 = 0.85 m
  const int ink = pixel(frame, corners.corners_px[3] + 0.25 * cell_px * inward);
  const int paper = pixel(frame, corners.corners_px[3] - 0.5 * cell_px * inward);
  EXPECT_LT(ink, 30);
  EXPECT_GT(paper, 140);
}

TEST(Renderer, RenderedTagEdgeLiesOnTheProjectedEdge) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_at(0, 0, 0.6);
  // Tag face 0.5 m, 2 m and 4 m ahead (cells of 600 * 0.02 / Z = 24, 6 and 3 px), off the pixel grid
  // by (0.013, 0.007) m. Along each row crossing the tag's left edge (the white border to black
  // transition), the grey level crosses the mid level where the projected edge is. The crossing is
  // found by linear interpolation between two pixels on a ramp one to two pixels wide, which is itself
  // off by up to ~0.1 px depending on the sub-pixel phase, hence the 0.1 px bound (a convention
  // mistake would be 0.5 px).
  for (const double depth_m : {0.5, 2.0, 4.0}) {
    const BoxView box = box_at(depth_m + 0.15, 0.013, 0.607);
    const cv::Mat frame = renderer.render(camera, scene_with(box));
    const TagCorners corners = renderer.project_tag(camera, box);
    const double edge_u = corners.corners_px[0].x();
    const double cell_px = (corners.corners_px[1].x() - corners.corners_px[0].x()) / 8.0;
    double crossing_sum = 0.0;
    int rows = 0;
    for (int v = static_cast<int>(std::ceil(corners.corners_px[3].y() + cell_px));
         v < corners.corners_px[0].y() - cell_px; ++v) {
      const uint8_t* row = frame.ptr<uint8_t>(v);
      const int u0 = static_cast<int>(std::floor(edge_u - 0.5 * cell_px));
      const int u1 = static_cast<int>(std::ceil(edge_u + 0.5 * cell_px));
      const double mid = 0.5 * (row[u0] + row[u1]);
      for (int u = u0; u < u1; ++u) {
        if (row[u] >= mid && row[u + 1] < mid) {
          crossing_sum += u + (row[u] - mid) / static_cast<double>(row[u] - row[u + 1]);
          ++rows;
          break;
        }
      }
    }
    ASSERT_GT(rows, 10) << depth_m;
    EXPECT_NEAR(crossing_sum / rows, edge_u, 0.1) << depth_m;
  }
}

TEST(Renderer, ExposureGainScalesTheImage) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_at(0, 0, 0.5);
  const SceneView scene = scene_with(box_at(2, 0, 0.5));
  const double normal = cv::mean(renderer.render(camera, scene))[0];
  renderer.set_exposure_gain(0.5);
  const double dark = cv::mean(renderer.render(camera, scene))[0];
  // Half the radiance: half the mean grey level (within rounding, no saturation at gain 1).
  EXPECT_NEAR(dark, 0.5 * normal, 1.0);
}

TEST(Renderer, BlurSoftensTheTagEdges) {
  CameraConfig blurred_config = noiseless();
  blurred_config.blur_px = 1.5;
  CameraRenderer sharp(noiseless());
  CameraRenderer blurred(blurred_config);
  const Pose3 camera = camera_at(0, 0, 0.5);
  const SceneView scene = scene_with(box_at(1.5, 0, 0.5));
  const cv::Rect tag_box(270, 190, 100, 100);  // the tag is ~70 px wide around the image centre
  cv::Mat sharp_laplacian;
  cv::Mat blurred_laplacian;
  cv::Laplacian(sharp.render(camera, scene)(tag_box), sharp_laplacian, CV_32F);
  cv::Laplacian(blurred.render(camera, scene)(tag_box), blurred_laplacian, CV_32F);
  // A Gaussian of sigma 1.5 removes most of the edge energy: well under half remains.
  EXPECT_LT(cv::norm(blurred_laplacian), 0.5 * cv::norm(sharp_laplacian));
  EXPECT_GT(cv::norm(blurred_laplacian), 0.0);
}

TEST(Renderer, TagPartlyOutOfFrameDrawsTheVisiblePart) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_at(0, 0, 0.5);
  // Tag centre 0.62 m left at depth 1.25: u = 319.5 - 600 * 0.62 / 1.25 = 21.9 px, the tag is
  // 600 * 0.16 / 1.25 = 76.8 px wide, so its left corners (u = -16.5) are cut by the image edge.
  const BoxView box = box_at(1.4, 0.62, 0.5);
  const TagCorners corners = renderer.project_tag(camera, box);
  EXPECT_TRUE(corners.in_front);
  EXPECT_FALSE(corners.in_image);
  const cv::Mat background = renderer.render(camera, {});
  const cv::Mat frame = renderer.render(camera, scene_with(box));
  EXPECT_GT(cv::norm(frame(cv::Rect(0, 200, 60, 80)), background(cv::Rect(0, 200, 60, 80)), cv::NORM_L1), 0.0);
  // Nothing is drawn on the right half.
  EXPECT_EQ(cv::norm(frame(cv::Rect(330, 0, 310, 480)), background(cv::Rect(330, 0, 310, 480)), cv::NORM_INF), 0.0);
}

TEST(Renderer, TagStraddlingTheCameraPlaneLeavesNoMirrorImage) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_at(0, 0, 0.5);
  // Box turned 90 deg so its tag face (box -x) faces world -y, towards the camera; the face lies in
  // the plane y = 0.03 and spans x in [-0.15, 0.15]: half of it is behind the camera. Its visible part
  // projects left of u = 319.5 - 600 * 0.03 / 0.15 = 199.5; a mirror of the part behind would land
  // right of the centre column.
  BoxView box = box_at(0.0, 0.18, 0.5);
  box.world_from_box.rotation = Eigen::AngleAxisd(0.5 * std::numbers::pi, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_FALSE(renderer.project_tag(camera, box).in_front);
  const cv::Mat background = renderer.render(camera, {});
  const cv::Mat frame = renderer.render(camera, scene_with(box));
  EXPECT_GT(cv::norm(frame(cv::Rect(0, 0, 190, 480)), background(cv::Rect(0, 0, 190, 480)), cv::NORM_L1), 0.0);
  EXPECT_EQ(cv::norm(frame(cv::Rect(320, 0, 320, 480)), background(cv::Rect(320, 0, 320, 480)), cv::NORM_INF), 0.0);
}

TEST(Renderer, SceneEntirelyBehindTheCameraLeavesTheBackground) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_at(0, 0, 0.5);
  SceneView scene = scene_with(box_at(-2.0, 0.0, 0.5));
  TableView table;
  table.world_from_table.translation_m = Eigen::Vector3d(-2.0, 0.0, 0.35);
  scene.table = table;
  PersonView person;
  person.world_from_person.translation_m = Eigen::Vector3d(-1.0, 0.3, 0.0);
  scene.person = person;
  EXPECT_EQ(cv::norm(renderer.render(camera, scene), renderer.render(camera, {}), cv::NORM_INF), 0.0);
}

TEST(Renderer, CameraInsideTheBoxDoesNotCrash) {
  CameraRenderer renderer(CameraConfig{});
  const cv::Mat frame = renderer.render(camera_at(0, 0, 0.5), scene_with(box_at(0.05, 0.0, 0.5)));
  EXPECT_EQ(frame.rows, 480);
}

TEST(Renderer, BoxOnTableSeenFromAboveCoversTheTableTop) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_pitched_down(0, 0, 1.4, 0.5);
  TableView table;
  table.world_from_table.translation_m = Eigen::Vector3d(1.2, 0.0, 0.75);
  const BoxView box = box_at(1.2, 0.0, 0.75 + 0.15);
  SceneView both = scene_with(box);
  both.table = table;
  // The box's top face centre (1.2, 0, 1.05) must show the box, not the table drawn over it.
  const Eigen::Vector2d top = project(CameraIntrinsics{}, camera.inverse().transform(Eigen::Vector3d(1.2, 0.0, 1.05)));
  EXPECT_EQ(pixel(renderer.render(camera, both), top), pixel(renderer.render(camera, scene_with(box)), top));
}

TEST(Renderer, BoxOnTableSeenFromBelowIsHiddenByTheTop) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_at(0, 0, 0.3);
  TableView table;
  table.world_from_table.translation_m = Eigen::Vector3d(1.5, 0.0, 0.75);
  // The box sits at the back of the 0.8 m deep top: its front face is at x = 1.75, 0.35 m behind the
  // table's front edge (x = 1.1). A point 2 cm above the box's bottom, seen from 0.3 m height, is hidden by
  // the slab (the ray crosses z = 0.71..0.75 at x ~ 1.6 to 1.75, over the top).
  const BoxView box = box_at(1.9, 0.0, 0.75 + 0.15);
  SceneView both = scene_with(box);
  both.table = table;
  SceneView table_only;
  table_only.table = table;
  const Eigen::Vector2d hidden = project(CameraIntrinsics{}, camera.inverse().transform(Eigen::Vector3d(1.75, 0.0, 0.77)));
  EXPECT_EQ(pixel(renderer.render(camera, both), hidden), pixel(renderer.render(camera, table_only), hidden));
  // From this low camera no part of the box is in view at all: a ray over the slab's front edge
  // (z = 0.75 at x = 1.1) climbs 0.41 m a metre, so at the box face (x = 1.75) it is above z = 1.02,
  // beyond the image's top edge there (z = 0.3 + 1.75 * 239.5 / 600 = 1.0). From 1.2 m up, looking
  // down at the same face point beside the tag (y = 0.13 m, z = 0.95 m), the box shows: row
  // 239.5 + (1.2 - 0.95) / 1.75 * 600 = 325.
  const Pose3 high = camera_at(0, 0, 1.2);
  const Eigen::Vector2d shown = project(CameraIntrinsics{}, high.inverse().transform(Eigen::Vector3d(1.75, 0.13, 0.95)));
  EXPECT_NE(pixel(renderer.render(high, both), shown), pixel(renderer.render(high, table_only), shown));
}

TEST(Renderer, PersonCarryingTheBoxIsBehindIt) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_at(0, 0, 1.0);
  PersonView person;
  person.world_from_person.translation_m = Eigen::Vector3d(2.5, 0.0, 0.0);
  const BoxView box = box_at(2.1, 0.0, 1.0);  // held in front of the torso, tag towards the camera
  SceneView both = scene_with(box);
  both.person = person;
  const TagCorners corners = renderer.project_tag(camera, box);
  // The tag centre pixel is the same with and without the person behind.
  EXPECT_EQ(pixel(renderer.render(camera, both), corners.centre_px),
            pixel(renderer.render(camera, scene_with(box)), corners.centre_px));
}

TEST(Renderer, InvalidObjectsAreSkippedAndCounted) {
  CameraRenderer renderer(noiseless());
  const Pose3 camera = camera_at(0, 0, 0.5);
  SceneView scene = scene_with(box_at(2, 0, 0.5));
  scene.box->tag_id = 587;  // tag36h11 has 587 codes: 0..586
  TableView table;
  table.size_m = Eigen::Vector3d(0.8, -0.6, 0.75);
  scene.table = table;
  PersonView person;
  person.height_m = std::nan("");
  scene.person = person;
  const cv::Mat frame = renderer.render(camera, scene);
  EXPECT_EQ(cv::norm(frame, renderer.render(camera, {}), cv::NORM_INF), 0.0);
  EXPECT_EQ(renderer.counters().invalid_boxes, 1U);
  EXPECT_EQ(renderer.counters().invalid_tables, 1U);
  EXPECT_EQ(renderer.counters().invalid_people, 1U);
  scene.box->tag_id = 5;
  scene.box->size_m.x() = 0.0;
  renderer.render(camera, scene);
  EXPECT_EQ(renderer.counters().invalid_boxes, 2U);
}

TEST(Renderer, NonFiniteCameraPoseGivesABlackFrameAndIsCounted) {
  CameraRenderer renderer(CameraConfig{});
  Pose3 camera = camera_at(0, 0, 0.5);
  camera.translation_m.x() = std::nan("");
  const cv::Mat frame = renderer.render(camera, scene_with(box_at(2, 0, 0.5)));
  EXPECT_EQ(cv::countNonZero(frame), 0);
  EXPECT_EQ(renderer.counters().invalid_camera_poses, 1U);
  camera = camera_at(0, 0, 0.5);
  camera.rotation(0, 0) = std::numeric_limits<double>::infinity();
  renderer.render(camera, {});
  EXPECT_EQ(renderer.counters().invalid_camera_poses, 2U);
}

TEST(Renderer, CameraLookingStraightDownOrUpStillRenders) {
  CameraRenderer renderer(CameraConfig{});
  // Pitch beyond the background's +-30 degree range is clamped there; the objects stay exact.
  for (const double pitch_down_rad : {0.5 * std::numbers::pi, -0.5 * std::numbers::pi, 1.2}) {
    const cv::Mat frame = renderer.render(camera_pitched_down(0, 0, 0.5, pitch_down_rad), scene_with(box_at(0.3, 0, 0.0)));
    EXPECT_EQ(frame.rows, 480);
  }
}

TEST(Renderer, BackgroundFollowsTheCameraYaw) {
  CameraRenderer renderer(noiseless());
  // Turning left by 0.05 rad moves the scene right by about 600 * 0.05 = 30 px.
  Pose3 turned = camera_at(0, 0, 0.5);
  turned.rotation = Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()).toRotationMatrix() * turned.rotation;
  const cv::Mat straight = renderer.render(camera_at(0, 0, 0.5), {});
  const cv::Mat left = renderer.render(turned, {});
  EXPECT_EQ(cv::norm(straight(cv::Rect(100, 0, 400, 480)), left(cv::Rect(130, 0, 400, 480)), cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace fogbot::sim
