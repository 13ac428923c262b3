// The camera side of the server's network thread: its loss reports to the edge and its samples of
// the newest usable frame's age, with injected time (the frames are not JPEG: no detection is asked
// of them here, only their assembly).
#include "server/camera_ingest.hpp"

#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "protocol/fec_fragmenter.hpp"

namespace fogbot::server {
namespace {

constexpr std::uint32_t kRobot = 10;

struct Sent {
  std::vector<protocol::FrameFragment> fragments;
  std::vector<std::vector<std::uint8_t>> bytes;
};

Sent frame(protocol::FecFragmenter& fragmenter, std::uint32_t id, std::int64_t capture_us, std::uint8_t parity) {
  const std::vector<std::uint8_t> jpeg(3000, static_cast<std::uint8_t>(id));
  Sent sent;
  fragmenter.send(protocol::FrameInfo{id, capture_us, 640, 480}, jpeg, parity, [&](const protocol::FrameFragment& f) {
    sent.fragments.push_back(f);
    sent.bytes.emplace_back(f.data.begin(), f.data.end());
  }, 1000);
  for (std::size_t i = 0; i < sent.fragments.size(); ++i) sent.fragments[i].data = sent.bytes[i];
  return sent;
}

TEST(CameraIngest, ReportsLossEvery250MsAndSamplesTheNewestFramesAge) {
  CameraIngest ingest(vision::DetectorConfig{}, vision::ThreadPriority::normal, nullptr, 5.0);
  protocol::FecFragmenter fragmenter;
  std::vector<protocol::CameraFeedback> reports;
  std::vector<double> ages;
  const auto tick = [&](std::int64_t now_us, std::optional<std::int64_t> offset_us) {
    ingest.on_service_tick(
        now_us, [&](std::uint32_t id, const protocol::CameraFeedback& f) {
          EXPECT_EQ(id, kRobot);
          reports.push_back(f);
        },
        [&](std::uint32_t, std::int64_t capture_us) -> std::optional<std::int64_t> {
          if (!offset_us) return std::nullopt;
          return capture_us + *offset_us;
        });
  };
  tick(0, 0);
  EXPECT_TRUE(reports.empty());  // no stream yet
  // 20 frames of 3 data + 2 parity, each losing its fragment 1: all recovered. Each fragment
  // arrives 5 ms after it was sent (on the robot's clock), so the stream's delay never rises.
  std::uint32_t bytes = 0;
  for (std::uint32_t id = 1; id <= 20; ++id) {
    const Sent s = frame(fragmenter, id, 1000 * id, 2);
    for (std::size_t i = 0; i < s.fragments.size(); ++i) {
      if (i == 1) continue;
      ingest.on_fragment(kRobot, s.fragments[i], 1000 * id - 5000, 1000 * id, [] { return false; });
      bytes += static_cast<std::uint32_t>(protocol::fragment_wire_bytes(s.fragments[i]));
    }
  }
  EXPECT_EQ(ingest.counts(kRobot).assembly.recovered, 20u);
  // The first tick of a stream reports at once; the next report is due 250 ms later.
  tick(100'000, std::nullopt);  // the robot's clock is not synchronised: no age sample
  tick(200'000, std::int64_t{50'000});
  tick(350'000, std::int64_t{50'000});
  ASSERT_EQ(reports.size(), 2u);
  // Frames 1..4 are settled (20 frames seen, 16 wait): 4 x 5 expected, 4 lost in 4 runs; the bytes
  // of the 80 fragments that arrived, and no queueing delay.
  EXPECT_EQ(reports[1], (protocol::CameraFeedback{20, 4, 4, protocol::StreamRateReport{bytes, 0}}));
  // The newest frame (20) was captured at 20 ms robot time = 70 ms server time: 130 ms and 280 ms old.
  const auto streams = ingest.streams();
  ASSERT_EQ(streams.size(), 1u);
  ASSERT_NE(streams[0].newest_frame_age_ms, nullptr);
  EXPECT_EQ(streams[0].newest_frame_age_ms->values(), (std::vector<double>{130.0, 280.0}));
  // Each frame completes at its third fragment (0, 2 and parity 3); parity 4 comes after and is
  // outdated: 20 parity fragments taken, 20 outdated.
  EXPECT_EQ(streams[0].assembly.parity_fragments, 20u);
  EXPECT_EQ(streams[0].assembly.outdated, 20u);
}

}  // namespace
}  // namespace fogbot::server
