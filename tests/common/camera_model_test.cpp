#include "common/camera_model.hpp"

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "common/camera_model_file.hpp"

namespace fogbot::camera {
namespace {

CameraModel phone_with_barrel() {
  CameraModel m;
  m.k1 = -0.25;
  m.k2 = 0.08;
  m.p1 = 0.001;
  m.p2 = -0.0005;
  m.k3 = -0.01;
  return m;
}

TEST(CameraModel, DefaultsAreTheSimulatedPhoneCameraWithoutDistortion) {
  const CameraModel m;
  EXPECT_EQ(m.problem(), nullptr);
  EXPECT_FALSE(m.distorted());
  EXPECT_TRUE(phone_with_barrel().distorted());
  EXPECT_FALSE(phone_with_barrel().pinhole().distorted());
  EXPECT_EQ(phone_with_barrel().pinhole().fx_px, 600.0);
}

TEST(CameraModel, EveryBadFieldIsNamed) {
  auto refused = [](CameraModel m, const char* field) {
    ASSERT_NE(m.problem(), nullptr) << field;
    EXPECT_NE(std::string(m.problem()).find(field), std::string::npos) << m.problem();
    EXPECT_THROW(m.validate(), std::invalid_argument);
  };
  CameraModel m;
  m.width_px = 8;
  refused(m, "width_px");
  m = CameraModel{};
  m.fx_px = 0;
  refused(m, "fx_px");
  m = CameraModel{};
  m.fy_px = std::nan("");
  refused(m, "fy_px");
  m = CameraModel{};
  m.cx_px = 700;  // beyond 639.5
  refused(m, "principal point");
  m = CameraModel{};
  m.k2 = 51;
  refused(m, "k2");
  m = CameraModel{};
  m.p1 = std::numeric_limits<double>::infinity();
  refused(m, "p1");
  // Strong barrel: r_d = r (1 - 2 r^2) peaks at r = 1/sqrt(6) = 0.41, r_d = 0.27, short of the
  // corner radius sqrt(319.5^2 + 239.5^2 + ...) / 600 = 0.67: the image folds.
  m = CameraModel{};
  m.k1 = -2.0;
  refused(m, "folds");
  // Mild barrel of a phone: fine.
  EXPECT_EQ(phone_with_barrel().problem(), nullptr);
}

TEST(CameraModel, DistortionByHandAndItsInverse) {
  CameraModel m;
  m.k1 = -0.2;
  // x = 0.5, y = 0: r^2 = 0.25, scale 1 - 0.05 = 0.95 -> x_d = 0.475; in pixels 319.5 + 600 * 0.5 =
  // 619.5 -> 319.5 + 600 * 0.475 = 604.5.
  const Point2 d = distort_normalized(m, {0.5, 0.0});
  EXPECT_NEAR(d.x, 0.475, 1e-12);
  EXPECT_NEAR(d.y, 0.0, 1e-12);
  EXPECT_NEAR(distort_pixel(m, {619.5, 239.5}).x, 604.5, 1e-9);
  // Tangential: x = 0.1, y = 0.2, p1 = 0.01 only: x_d = x + 2 p1 x y = 0.1004, y_d = y + p1 (r^2 + 2 y^2)
  // = 0.2 + 0.01 (0.05 + 0.08) = 0.2013.
  CameraModel t;
  t.p1 = 0.01;
  const Point2 dt = distort_normalized(t, {0.1, 0.2});
  EXPECT_NEAR(dt.x, 0.1004, 1e-12);
  EXPECT_NEAR(dt.y, 0.2013, 1e-12);
  // Round trips over the whole image of a phone's lens, corners included.
  const CameraModel lens = phone_with_barrel();
  double worst = 0;
  for (double u = -0.5; u <= 639.5; u += 31.95) {
    for (double v = -0.5; v <= 479.5; v += 23.95) {
      const Point2 back = distort_pixel(lens, undistort_pixel(lens, {u, v}));
      worst = std::max(worst, std::hypot(back.x - u, back.y - v));
    }
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(PickupGeometry, DefaultsAreTheSimulatedGraspSpotAndBadFieldsAreNamed) {
  const CameraModel camera;
  PickupGeometry g;
  EXPECT_EQ(g.problem(camera), nullptr);
  // 600 * 0.16 / 213.33 = 0.45 m.
  EXPECT_NEAR(g.grasp_distance_m(camera), 0.45, 1e-9);
  g.box_tag_id = 587;
  EXPECT_NE(g.problem(camera), nullptr);
  g = PickupGeometry{};
  g.tag_size_m = 0;
  EXPECT_NE(std::string(g.problem(camera)).find("tag_size_m"), std::string::npos);
  g = PickupGeometry{};
  g.target_size_px = 480;  // the image is 480 px high
  EXPECT_NE(std::string(g.problem(camera)).find("target_size_px"), std::string::npos);
  g = PickupGeometry{};
  g.target_size_px = 10;  // 600 * 0.16 / 10 = 9.6 m
  EXPECT_NE(std::string(g.problem(camera)).find("grasp distance"), std::string::npos);
  g = PickupGeometry{};
  g.grasp_height_m = -0.1;
  EXPECT_NE(std::string(g.problem(camera)).find("grasp_height_m"), std::string::npos);
  EXPECT_THROW(g.validate(camera), std::invalid_argument);
  RobotCamera robot;
  EXPECT_EQ(robot.problem(), nullptr);
  robot.model.fx_px = -1;
  EXPECT_NE(robot.problem(), nullptr);
}

TEST(CameraModelFile, RoundTripsAndRefusesBadFiles) {
  const CameraModel lens = phone_with_barrel();
  const std::string text = camera_model_json(lens, CalibrationRecord{0.21, 18, "9x6"});
  EXPECT_EQ(parse_camera_model(text, "cam.json"), lens);
  auto refusal = [](const std::string& bad) {
    try {
      parse_camera_model(bad, "cam.json");
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refusal("not json").find("cam.json: not a JSON object"), std::string::npos);
  EXPECT_NE(refusal(R"({"format": "other"})").find("format"), std::string::npos);
  std::string missing = text;
  missing.replace(missing.find("\"fx_px\""), 7, "\"fz_px\"");
  EXPECT_NE(refusal(missing).find("fx_px"), std::string::npos);
  CameraModel folding = lens;
  folding.k1 = -2;
  folding.k2 = folding.k3 = 0;
  EXPECT_NE(refusal(camera_model_json(folding, {})).find("folds"), std::string::npos);
  EXPECT_THROW(read_camera_model_file("/nonexistent/cam.json"), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::camera
