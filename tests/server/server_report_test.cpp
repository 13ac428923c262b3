// The --report JSON: the keys the system tests and the scenario harness read, and their values.
#include "server/server_report.hpp"

#include <gtest/gtest.h>

#include "tests/server/relay_rig.hpp"

namespace fogbot::server {
namespace {

using namespace testing;

TEST(ServerReport, HasEveryKeyWithTheCountsItWasGiven) {
  RelayRig rig;
  rig.robot(kRobot);
  rig.hello(kSecondOperator, protocol::PeerRole::operator_console, 99);  // refused: no such robot
  rig.deliver(kOperator, protocol::Drive{});                           // unregistered
  NodeMeasurements measured;
  measured.frames_completed = 12;
  measured.views_sent = 3;
  measured.relay_us.add(40);
  measured.relay_us.add(60);
  DatagramCounts datagrams{100, 90, 1, {}};
  datagrams.rejects[static_cast<std::size_t>(protocol::Reject::bad_tag)] = 4;
  protocol::FrameAssembler::Stats assembly;
  assembly.fragments = 200;
  assembly.completed = 15;
  assembly.recovered = 6;
  assembly.evicted_incomplete = 2;
  assembly.parity_fragments = 40;
  assembly.inconsistent = 1;
  ReportSamples ages;
  ages.add(120);
  ages.add(180);
  const CameraStreamReport stream{kRobot, assembly, protocol::CameraFeedback{240, 30, 12, {}}, &ages};
  const nlohmann::json r = server_report(ServerReportInput{.run_s = 2.5,
                                                           .relay = rig.relay,
                                                           .datagrams = datagrams,
                                                           .measured = measured,
                                                           .cameras = {CameraReport{kRobot, 12, 2, 10, 1, 9, 0, true}},
                                                           .streams = {stream},
                                                           .net_priority = "normal",
                                                           .worker_priority = vision::ThreadPriority::idle});
  EXPECT_EQ(r["program"], "fogbot-server");
  EXPECT_EQ(r["run_s"], 2.5);
  EXPECT_EQ(r["sessions"], (nlohmann::json{{"open", 1},
                                           {"expired", 0},
                                           {"hellos", 2},
                                           {"refused", 1},
                                           {"refused_by_reason", {{"full", 0}, {"not_allowed", 0}, {"robot_unknown", 1}}}}));
  EXPECT_EQ(r["datagrams"], (nlohmann::json{{"received", 100},
                                            {"rejected", {{"bad_tag", 4}}},  // only the reasons that occurred
                                            {"sent", 90},
                                            {"send_errors", 1},
                                            {"unregistered", 1}}));
  for (const char* key : {"to_robot", "to_operator", "unsynced_drives_dropped", "no_robot", "net_priority",
                          "handling_us", "frame_handoff_us", "service_tick_us"}) {
    EXPECT_TRUE(r["relay"].contains(key)) << key;
  }
  EXPECT_EQ(r["relay"]["handling_us"]["count"], 2);
  EXPECT_EQ(r["relay"]["handling_us"]["max"], 60.0);
  EXPECT_EQ(r["relay"]["frame_handoff_us"], (nlohmann::json{{"count", 0}}));
  EXPECT_EQ(r["vision"]["frames_completed"], 12);
  EXPECT_EQ(r["vision"]["views_sent"], 3);
  EXPECT_EQ(r["vision"]["worker_priority"], "idle");
  for (const char* key : {"detections_sent", "detect_ms", "total_ms", "queue_ms"}) {
    EXPECT_TRUE(r["vision"].contains(key)) << key;
  }
  EXPECT_EQ(r["vision"]["per_robot"]["10"], (nlohmann::json{{"frames", 12},
                                                           {"submitted", 10},
                                                           {"before_detector_ready", 2},
                                                           {"dropped", 1},
                                                           {"processed", 9},
                                                           {"decode_errors", 0},
                                                           {"priority_applied", true}}));
  const auto& s = r["vision"]["streams"]["10"];
  EXPECT_EQ(s["frames_usable"], 15);
  EXPECT_EQ(s["frames_recovered"], 6);
  EXPECT_EQ(s["frames_lost"], 2);
  EXPECT_EQ(s["fragments"], 200);
  EXPECT_EQ(s["parity_fragments"], 40);
  EXPECT_EQ(s["refused"]["inconsistent"], 1);
  EXPECT_EQ(s["loss_reported"], (nlohmann::json{{"fragments_expected", 240}, {"fragments_lost", 30}, {"loss_runs", 12}}));
  EXPECT_EQ(s["newest_frame_age_ms"]["count"], 2);
  EXPECT_EQ(s["newest_frame_age_ms"]["max"], 180.0);
  EXPECT_EQ(r["pickups"], (nlohmann::json{{"started", 0},
                                          {"done", 0},
                                          {"failed", 0},
                                          {"cancelled", 0},
                                          {"time_s", {{"count", 0}}}}));
}

TEST(ServerReport, NetPriorityTextSaysWhatTheThreadGot) {
  EXPECT_STREQ(net_priority_text(vision::NetPriority::normal, std::nullopt), "normal");
  EXPECT_STREQ(net_priority_text(vision::NetPriority::realtime, std::nullopt), "realtime not applied");
  EXPECT_STREQ(net_priority_text(vision::NetPriority::realtime, true), "realtime");
  EXPECT_STREQ(net_priority_text(vision::NetPriority::realtime, false), "realtime refused");
}

TEST(ReportSamples, KeepsTheFirstSamplesUpToTheBound) {
  ReportSamples samples;
  for (std::size_t i = 0; i < kMaxReportSamples + 10; ++i) samples.add(static_cast<double>(i));
  ASSERT_EQ(samples.values().size(), kMaxReportSamples);
  EXPECT_EQ(samples.values().back(), static_cast<double>(kMaxReportSamples - 1));
}

}  // namespace
}  // namespace fogbot::server
