#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "console/core/session_records.hpp"

namespace fogbot::console {
namespace {

TEST(CommandRecord, CarriesTheFieldsOfItsKind) {
  Command arm;
  arm.kind = CommandKind::arm;
  arm.arm = ArmAction::clap;
  arm.copy = 2;
  const auto j = command_record(arm);
  EXPECT_EQ(j["kind"], "arm");
  EXPECT_EQ(j["arm"], "clap");
  EXPECT_EQ(j["copy"], 2);
  EXPECT_FALSE(j.contains("linear_mps"));
  Command drive;
  drive.drive.linear_mps = 0.3;
  EXPECT_DOUBLE_EQ(command_record(drive)["linear_mps"].get<double>(), 0.3);
}

TEST(LinkRecord, CarriesTheStatisticsAndTheSession) {
  LinkView link;
  link.stats.rtt_median_ms = 12.5;
  link.stats.health = LinkHealth::degraded;
  link.session_up = true;
  link.window_ms = 250;
  const auto j = link_record(link);
  EXPECT_DOUBLE_EQ(j["rtt_median_ms"].get<double>(), 12.5);
  EXPECT_EQ(j["health"], "degraded");
  EXPECT_EQ(j["session_up"], true);
  EXPECT_DOUBLE_EQ(j["edge_window_ms"].get<double>(), 250);
}

TEST(FoxgloveTime, SplitsNanosecondsIntoSecondsAndTheRest) {
  const auto t = foxglove_time(1'700'000'000'123'456'789ULL);
  EXPECT_EQ(t["sec"], 1'700'000'000ULL);
  EXPECT_EQ(t["nsec"], 123'456'789ULL);
}

TEST(CompressedImageRecord, IsBase64JpegWithItsTime) {
  const std::uint8_t jpeg[4] = {0xFF, 0xD8, 0xFF, 0xD9};
  const auto j = compressed_image_record(2'000'000'001ULL, "camera", jpeg);
  EXPECT_EQ(j["data"], "/9j/2Q==");
  EXPECT_EQ(j["format"], "jpeg");
  EXPECT_EQ(j["frame_id"], "camera");
  EXPECT_EQ(j["timestamp"]["sec"], 2);
  EXPECT_EQ(j["timestamp"]["nsec"], 1);
}

TEST(ImageAnnotationsRecord, DrawsTheScreensOverlaysHalfAPixelOn) {
  ImageOverlay overlay;
  overlay.centre_line = true;
  overlay.target_centre_x_px = 79.5;  // a 160 x 120 frame's centre in pixel-centre coordinates
  overlay.target_centre_y_px = 59.5;
  overlay.target_size_px = 40;
  overlay.tag_corners_px = std::array<PointPx, 4>{{{60, 40}, {100, 40}, {100, 80}, {60, 80}}};
  overlay.tag_id = 7;
  const auto j = image_annotations_record(5'000'000'000ULL, overlay, 160, 120);
  ASSERT_EQ(j["points"].size(), 3U);
  // Centre line (LINE_LIST = 4): x = (160 - 1) / 2 + 0.5 = 80, from the top edge 0 to the bottom 120.
  const auto& line = j["points"][0];
  EXPECT_EQ(line["type"], 4);
  EXPECT_DOUBLE_EQ(line["points"][0]["x"].get<double>(), 80);
  EXPECT_DOUBLE_EQ(line["points"][0]["y"].get<double>(), 0);
  EXPECT_DOUBLE_EQ(line["points"][1]["y"].get<double>(), 120);
  // Target box (LINE_LOOP = 2): centre 80, 60 in Foxglove's coordinates, half size 20: 60..100, 40..80.
  const auto& box = j["points"][1];
  EXPECT_EQ(box["type"], 2);
  EXPECT_DOUBLE_EQ(box["points"][0]["x"].get<double>(), 60);
  EXPECT_DOUBLE_EQ(box["points"][2]["y"].get<double>(), 80);
  EXPECT_DOUBLE_EQ(box["outline_color"]["g"].get<double>(), 230 / 255.0);
  // Tag outline: corner (60, 40) becomes (60.5, 40.5); red; labelled with its id at that corner.
  const auto& tag = j["points"][2];
  EXPECT_EQ(tag["type"], 2);
  EXPECT_EQ(tag["points"].size(), 4U);
  EXPECT_DOUBLE_EQ(tag["points"][0]["x"].get<double>(), 60.5);
  EXPECT_DOUBLE_EQ(tag["outline_color"]["r"].get<double>(), 1.0);
  ASSERT_EQ(j["texts"].size(), 1U);
  EXPECT_EQ(j["texts"][0]["text"], "tag 7");
  EXPECT_DOUBLE_EQ(j["texts"][0]["position"]["y"].get<double>(), 40.5);
  // Every annotation carries the image's time.
  for (const auto& p : j["points"]) EXPECT_EQ(p["timestamp"]["sec"], 5);
  EXPECT_EQ(j["texts"][0]["timestamp"]["sec"], 5);
}

TEST(ImageAnnotationsRecord, NothingToDrawGivesEmptyLists) {
  ImageOverlay overlay;
  overlay.centre_line = false;
  const auto j = image_annotations_record(0, overlay, 160, 120);
  EXPECT_TRUE(j["points"].empty());
  EXPECT_TRUE(j["texts"].empty());
  EXPECT_TRUE(j["circles"].empty());
  // A frame of no size gets no centre line even when asked for one.
  overlay.centre_line = true;
  EXPECT_TRUE(image_annotations_record(0, overlay, 0, 0)["points"].empty());
}

TEST(FrameTransformRecord, RotatesByTheHeadingAboutZ) {
  // Heading pi/2: q = (0, 0, sin(pi/4), cos(pi/4)) = (0, 0, 0.7071, 0.7071).
  const auto j = frame_transform_record(0, "odom", "base_link", 1.5, -2, std::numbers::pi / 2);
  EXPECT_EQ(j["parent_frame_id"], "odom");
  EXPECT_EQ(j["child_frame_id"], "base_link");
  EXPECT_DOUBLE_EQ(j["translation"]["x"].get<double>(), 1.5);
  EXPECT_DOUBLE_EQ(j["translation"]["y"].get<double>(), -2);
  EXPECT_DOUBLE_EQ(j["translation"]["z"].get<double>(), 0);
  EXPECT_NEAR(j["rotation"]["z"].get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_NEAR(j["rotation"]["w"].get<double>(), std::sqrt(0.5), 1e-12);
  EXPECT_DOUBLE_EQ(j["rotation"]["x"].get<double>(), 0);
}

TEST(LogRecord, CarriesLevelMessageAndName) {
  const auto j = log_record(3'000'000'000ULL, LogLevel::warning, "e-stop latched", "robot");
  EXPECT_EQ(j["level"], 3);
  EXPECT_EQ(j["message"], "e-stop latched");
  EXPECT_EQ(j["name"], "robot");
  EXPECT_EQ(j["timestamp"]["sec"], 3);
}

}  // namespace
}  // namespace fogbot::console
