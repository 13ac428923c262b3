#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "console/recording_file.hpp"

namespace fogbot::console {
namespace {

TEST(RecordingRecords, CarryTheFieldsOfTheirMessages) {
  protocol::Telemetry t;
  t.liveness_state = protocol::LivenessState::active;
  t.linear_mps = 0.25f;
  const nlohmann::json telemetry = telemetry_record(t);
  EXPECT_EQ(telemetry["liveness"], "active");
  EXPECT_FLOAT_EQ(telemetry["linear_mps"].get<float>(), 0.25f);
  for (const char* key : {"robot_time_us", "estopped", "fell", "height_m", "lean_rad", "window_ms", "rejected"}) {
    EXPECT_TRUE(telemetry.contains(key)) << key;
  }
  protocol::PickupStatus p;
  p.phase = protocol::PickupPhase::approach;
  EXPECT_EQ(pickup_record(p)["phase"], "approach");
  protocol::Detections d;
  d.count = 2;
  EXPECT_EQ(detections_record(d)["tags"].size(), 2U);
  d.count = 200;  // more than the array holds: bounded by it
  EXPECT_EQ(detections_record(d)["tags"].size(), d.tags.size());
  const nlohmann::json event = event_record(protocol::Event{protocol::EventCode::robot_fell, "tipped"});
  EXPECT_EQ(event["code"], "robot fell");
  EXPECT_EQ(event["text"], "tipped");
}

TEST(RecordingFile, WithoutAPathRecordsNothing) {
  RecordingFile recording("", 1024);
  recording.console_event("hello");
  recording.command(Command{});
  EXPECT_EQ(recording.messages(), 0U);
  recording.close();
}

TEST(RecordingFile, CountsWhatItWroteAndKeepsTheCountAfterClose) {
  const auto path = std::filesystem::temp_directory_path() / "fogbot_recording_file_test.mcap";
  {
    RecordingFile recording(path.string(), 1 << 20);
    recording.console_event("started");
    recording.command(Command{});
    recording.telemetry(protocol::Telemetry{});
    EXPECT_EQ(recording.messages(), 3U);
    recording.close();
    EXPECT_EQ(recording.messages(), 3U);
    recording.console_event("after close");  // ignored
    EXPECT_EQ(recording.messages(), 3U);
  }
  // MCAP ends with its 8-byte magic: \x89MCAP0\r\n.
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GE(bytes.size(), 8U);
  EXPECT_EQ(bytes.substr(bytes.size() - 8), std::string("\x89MCAP0\r\n"));
  std::filesystem::remove(path);
}

TEST(RecordingFile, AnUnwritablePathThrows) {
  EXPECT_THROW(RecordingFile("/nonexistent-dir/x.mcap", 1024), std::runtime_error);
}

}  // namespace
}  // namespace fogbot::console
