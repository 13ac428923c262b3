// PickupConfig's validation and the tolerance test shared by the law and the grasp supervision.
#include "server/ibvs/pickup_config.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "server/ibvs/pickup_controller.hpp"

namespace fogbot::server::ibvs {
namespace {

TEST(PickupConfig, BadConfigThrowsWithTheFieldName) {
  auto expect_bad = [](auto mutate, const std::string& field) {
    PickupConfig c;
    mutate(c);
    try {
      validate(c, CameraModel{});
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_bad([](PickupConfig& c) { c.tag_size_m = 0; }, "tag_size_m");
  expect_bad([](PickupConfig& c) { c.target_size_px = 500; }, "target_size_px");
  expect_bad([](PickupConfig& c) { c.target_x_px = 640; }, "target_x_px");
  expect_bad([](PickupConfig& c) { c.target_y_px = -1; }, "target_y_px");
  expect_bad([](PickupConfig& c) { c.tolerance_y_px = -1; }, "tolerances");
  expect_bad([](PickupConfig& c) { c.tolerance_size_px = 200; }, "tolerance_size_px");
  expect_bad([](PickupConfig& c) { c.lambda_per_s = std::nan(""); }, "lambda_per_s");
  expect_bad([](PickupConfig& c) { c.lambda_per_s = 11; }, "lambda_per_s / rate_hz");  // 11/5 > 2
  expect_bad([](PickupConfig& c) { c.rate_hz = 0; }, "rate_hz");
  expect_bad([](PickupConfig& c) { c.coast_us = -1; }, "coast_us");
  expect_bad([](PickupConfig& c) { c.frame_timeout_us = 0; }, "frame_timeout_us");
  expect_bad([](PickupConfig& c) { c.search_sweep_rad = 4; }, "search_sweep_rad");
  expect_bad([](PickupConfig& c) { c.search_timeout_us = -1; }, "search_timeout_us");
  expect_bad([](PickupConfig& c) { c.occlusion_wait_us = -1; }, "occlusion_wait_us");
  expect_bad([](PickupConfig& c) { c.search_reverse_m = -0.1; }, "search_reverse_m");
  expect_bad([](PickupConfig& c) { c.search_near_field_m = 0; }, "search_near_field_m");
  expect_bad([](PickupConfig& c) { c.search_return_standoff_m = 0.5; }, "search_return_standoff_m");  // < 0.6
  expect_bad([](PickupConfig& c) { c.search_return_speed_mps = std::nan(""); }, "search_return_speed_mps");
  expect_bad([](PickupConfig& c) { c.search_return_max_m = -1; }, "search_return_max_m");
  expect_bad([](PickupConfig& c) { c.search_return_timeout_us = -1; }, "search_return_timeout_us");
  expect_bad([](PickupConfig& c) { c.max_linear_mps = 0; }, "speed limits");
  expect_bad([](PickupConfig& c) { c.dwell_steps = 0; }, "dwell_steps");
  expect_bad([](PickupConfig& c) { c.commit_fraction = 1.1; }, "commit_fraction");
  expect_bad([](PickupConfig& c) { c.max_retries = -1; }, "max_retries");
  expect_bad([](PickupConfig& c) { c.backoff_speed_mps = 1.0; }, "backoff_speed_mps");
  expect_bad([](PickupConfig& c) { c.box_moved_factor = 0.5; }, "box_moved_factor");
  expect_bad([](PickupConfig& c) { c.box_moved_frames = 0; }, "box_moved_frames");
  expect_bad([](PickupConfig& c) { c.target_tag_id = -2; }, "target_tag_id");
  expect_bad([](PickupConfig& c) { c.search_yaw_rate_radps = -1.0; }, "search_yaw_rate_radps");
  expect_bad([](PickupConfig& c) { c.search_too_close_factor = 0.0; }, "search_too_close_factor");
  expect_bad([](PickupConfig& c) { c.search_reverse_speed_mps = 0; }, "search_reverse_speed_mps");
  expect_bad([](PickupConfig& c) { c.grasp_timeout_us = 0; }, "grasp_timeout_us");
  expect_bad([](PickupConfig& c) { c.pixel_noise_px = 0; }, "pixel_noise_px");
  expect_bad([](PickupConfig& c) { c.target_accel_noise_mps2 = 0; }, "target_accel_noise_mps2");
  EXPECT_NO_THROW(validate(PickupConfig{}, CameraModel{}));
}

TEST(PickupConfig, TheControllerValidatesBeforeBuildingItsUnits) {
  // The tracker would refuse a zero acceleration noise too, but in its own words: the controller's
  // message names PickupConfig's field. A bad camera is refused as well.
  PickupConfig c;
  c.target_accel_noise_mps2 = 0;
  try {
    PickupController controller(c, CameraModel{});
    ADD_FAILURE() << "accepted target_accel_noise_mps2 = 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("PickupConfig: target_accel_noise_mps2"), std::string::npos)
        << e.what();
  }
  CameraModel camera;
  camera.fx_px = -1;
  EXPECT_THROW(PickupController(PickupConfig{}, camera), std::invalid_argument);
  EXPECT_NO_THROW(PickupController(PickupConfig{}, CameraModel{}));
}

TEST(PickupConfig, WithinToleranceIsInclusiveOnEveryAxis) {
  // Tolerances 10, 10, 7.5 px; factor 2 gives 20, 20, 15 px.
  const PickupConfig c;
  EXPECT_TRUE(within_tolerance(c, 10, -10, 7.5, 1.0));
  EXPECT_FALSE(within_tolerance(c, 10.01, 0, 0, 1.0));
  EXPECT_FALSE(within_tolerance(c, 0, -10.01, 0, 1.0));
  EXPECT_FALSE(within_tolerance(c, 0, 0, -7.51, 1.0));
  EXPECT_TRUE(within_tolerance(c, -20, 20, 15, 2.0));
  EXPECT_FALSE(within_tolerance(c, 0, 0, 15.01, 2.0));
  // 0.7 of the tolerances (the commit window): 7, 7, 5.25 px.
  EXPECT_TRUE(within_tolerance(c, 7, 7, 5.25, 0.7));
  EXPECT_FALSE(within_tolerance(c, 7.01, 0, 0, 0.7));
}

}  // namespace
}  // namespace fogbot::server::ibvs
