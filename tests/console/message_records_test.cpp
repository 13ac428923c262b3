#include <gtest/gtest.h>

#include "console/message_records.hpp"

namespace fogbot::console {
namespace {

TEST(MessageRecords, TelemetryCarriesEveryFieldByName) {
  protocol::Telemetry t;
  t.liveness_state = protocol::LivenessState::active;
  t.active_source = protocol::CommandSource::teleop;
  t.linear_mps = 0.25f;
  t.odom_x_m = 1.5f;
  t.teleop.window_ms = 250;
  t.teleop.lost = 3;
  const nlohmann::json telemetry = telemetry_record(t);
  EXPECT_EQ(telemetry["liveness"], "active");
  EXPECT_EQ(telemetry["active_source"], "teleop");
  EXPECT_FLOAT_EQ(telemetry["linear_mps"].get<float>(), 0.25f);
  EXPECT_FLOAT_EQ(telemetry["odom_x_m"].get<float>(), 1.5f);
  EXPECT_FLOAT_EQ(telemetry["window_ms"].get<float>(), 250);
  EXPECT_EQ(telemetry["teleop"]["lost"], 3);
  for (const char* key : {"robot_time_us", "estopped", "fell", "height_m", "lean_rad", "arm_phase", "rejected",
                          "setpoint_linear_mps", "pickup_source"}) {
    EXPECT_TRUE(telemetry.contains(key)) << key;
  }
  t.active_source.reset();
  EXPECT_EQ(telemetry_record(t)["active_source"], "none");
}

TEST(MessageRecords, PoseIsTheOdometryFromOdomToBaseLink) {
  protocol::Telemetry t;
  t.odom_x_m = 2;
  t.odom_y_m = -1;
  const auto pose = pose_record(t, 1'000'000'000ULL);
  EXPECT_EQ(pose["parent_frame_id"], "odom");
  EXPECT_EQ(pose["child_frame_id"], "base_link");
  EXPECT_DOUBLE_EQ(pose["translation"]["x"].get<double>(), 2);
  EXPECT_DOUBLE_EQ(pose["translation"]["y"].get<double>(), -1);
  EXPECT_DOUBLE_EQ(pose["rotation"]["w"].get<double>(), 1);  // heading 0
  EXPECT_EQ(pose["timestamp"]["sec"], 1);
}

TEST(MessageRecords, PickupAndDetectionsByName) {
  protocol::PickupStatus p;
  p.phase = protocol::PickupPhase::approach;
  EXPECT_EQ(pickup_record(p)["phase"], "approach");
  protocol::Detections d;
  d.count = 2;
  EXPECT_EQ(detections_record(d)["tags"].size(), 2U);
  d.count = 200;  // more than the array holds: bounded by it
  EXPECT_EQ(detections_record(d)["tags"].size(), d.tags.size());
}

TEST(MessageRecords, EventsAreLogsWithALevelByMeaning) {
  const nlohmann::json fell = event_record(protocol::Event{protocol::EventCode::robot_fell, "tipped"}, 5);
  EXPECT_EQ(fell["message"], "robot fell: tipped");
  EXPECT_EQ(fell["name"], "robot");
  EXPECT_EQ(fell["level"], 4);  // ERROR
  EXPECT_EQ(event_record(protocol::Event{protocol::EventCode::estop_latched, ""}, 5)["message"], "e-stop latched");
  EXPECT_EQ(event_level(protocol::EventCode::estop_latched), LogLevel::warning);
  EXPECT_EQ(event_level(protocol::EventCode::pickup_succeeded), LogLevel::info);
}

}  // namespace
}  // namespace fogbot::console
