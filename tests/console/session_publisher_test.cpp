#include <gtest/gtest.h>

#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "console/session_publisher.hpp"

namespace fogbot::console {
namespace {

// A sink that takes the channels it is told to and keeps what it got.
class FakeSink final : public SessionSink {
 public:
  struct Got {
    SessionChannel channel;
    std::uint64_t time_ns;
    std::shared_ptr<const std::string> json;
  };
  explicit FakeSink(std::set<SessionChannel> takes) : takes_(std::move(takes)) {}
  bool takes(SessionChannel channel) const override { return takes_.contains(channel); }
  void take(SessionChannel channel, std::uint64_t time_ns, const std::shared_ptr<const std::string>& json) override {
    got.push_back({channel, time_ns, json});
  }
  std::vector<Got> got;

 private:
  std::set<SessionChannel> takes_;
};

std::set<SessionChannel> every_channel() { return {kSessionChannels.begin(), kSessionChannels.end()}; }

// The clock counts up by one second per reading, from 1 s.
SessionPublisher::WallClock counting_clock() {
  return [t = std::uint64_t{0}]() mutable { return t += 1'000'000'000ULL; };
}

TEST(SessionPublisher, EverySinkGetsTheSameRecordAtTheSameTime) {
  FakeSink recording(every_channel());
  FakeSink live(every_channel());
  SessionPublisher publisher(counting_clock());
  publisher.add_sink(&recording);
  publisher.add_sink(&live);
  publisher.add_sink(nullptr);  // ignored
  publisher.pickup(protocol::PickupStatus{});
  ASSERT_EQ(recording.got.size(), 1U);
  ASSERT_EQ(live.got.size(), 1U);
  EXPECT_EQ(recording.got[0].json, live.got[0].json);  // built once, shared
  EXPECT_EQ(recording.got[0].time_ns, 1'000'000'000ULL);
  EXPECT_EQ(live.got[0].channel, SessionChannel::pickup);
}

TEST(SessionPublisher, TelemetryGivesThePoseAtTheSameTime) {
  FakeSink sink(every_channel());
  SessionPublisher publisher(counting_clock());
  publisher.add_sink(&sink);
  protocol::Telemetry t;
  t.odom_x_m = 1;
  publisher.telemetry(t);
  ASSERT_EQ(sink.got.size(), 2U);
  EXPECT_EQ(sink.got[0].channel, SessionChannel::telemetry);
  EXPECT_EQ(sink.got[1].channel, SessionChannel::pose);
  EXPECT_EQ(sink.got[0].time_ns, sink.got[1].time_ns);
  const auto pose = nlohmann::json::parse(*sink.got[1].json);
  EXPECT_EQ(pose["timestamp"]["sec"], 1);
  EXPECT_DOUBLE_EQ(pose["translation"]["x"].get<double>(), 1);
}

TEST(SessionPublisher, ACameraFrameAndItsAnnotationsShareOneTime) {
  FakeSink sink(every_channel());
  SessionPublisher publisher(counting_clock());
  publisher.add_sink(&sink);
  const std::uint8_t jpeg[4] = {0xFF, 0xD8, 0xFF, 0xD9};
  ImageOverlay overlay;
  overlay.target_size_px = 10;
  publisher.camera(jpeg, 160, 120, overlay);
  ASSERT_EQ(sink.got.size(), 2U);
  EXPECT_EQ(sink.got[0].channel, SessionChannel::camera);
  EXPECT_EQ(sink.got[1].channel, SessionChannel::annotations);
  const auto image = nlohmann::json::parse(*sink.got[0].json);
  const auto annotations = nlohmann::json::parse(*sink.got[1].json);
  EXPECT_EQ(image["timestamp"], annotations["points"][0]["timestamp"]);
  EXPECT_EQ(sink.got[0].time_ns, sink.got[1].time_ns);
}

TEST(SessionPublisher, EventsCommandsAndDetectionsGoToTheirChannels) {
  FakeSink sink(every_channel());
  SessionPublisher publisher(counting_clock());
  publisher.add_sink(&sink);
  publisher.robot_event(protocol::Event{protocol::EventCode::robot_fell, ""});
  publisher.console_event("quit");
  publisher.command(Command{});
  publisher.detections(protocol::Detections{});
  ASSERT_EQ(sink.got.size(), 4U);
  EXPECT_EQ(sink.got[0].channel, SessionChannel::log);
  EXPECT_EQ(nlohmann::json::parse(*sink.got[1].json)["name"], "console");
  EXPECT_EQ(sink.got[2].channel, SessionChannel::command);
  EXPECT_EQ(sink.got[3].channel, SessionChannel::detections);
}

TEST(SessionPublisher, NothingIsBuiltForAChannelNoSinkTakes) {
  FakeSink sink({SessionChannel::telemetry});
  int readings = 0;
  SessionPublisher publisher([&] { return static_cast<std::uint64_t>(++readings); });
  publisher.add_sink(&sink);
  protocol::Telemetry t;
  publisher.telemetry(t);  // telemetry taken, pose not
  const std::uint8_t jpeg[1] = {0};
  publisher.camera(jpeg, 1, 1, ImageOverlay{});
  ASSERT_EQ(sink.got.size(), 1U);
  EXPECT_EQ(sink.got[0].channel, SessionChannel::telemetry);
}

TEST(SessionPublisher, TheLinkGoesOutOncePerLinkPeriod) {
  FakeSink sink(every_channel());
  SessionPublisher publisher(counting_clock(), 200'000);
  publisher.add_sink(&sink);
  // Ticks every 20 ms for 1 s: sent at 0, 200, 400, 600, 800 and 1000 ms = 6 times.
  for (std::int64_t t = 0; t <= 1'000'000; t += 20'000) publisher.link(LinkView{}, t);
  EXPECT_EQ(sink.got.size(), 6U);
}

TEST(SessionPublisher, RefusesABadLinkPeriodOrNoClock) {
  EXPECT_THROW(SessionPublisher(wall_clock_ns, 0), std::invalid_argument);
  EXPECT_THROW(SessionPublisher(SessionPublisher::WallClock{}), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::console
