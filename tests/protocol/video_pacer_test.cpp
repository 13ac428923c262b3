#include "protocol/video_pacer.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

namespace fogbot::protocol {
namespace {

// A frame of `n` fragments of `data` bytes each (wire size data + 88: header 26, fields 30, tag 32).
struct TestFrame {
  std::vector<std::vector<std::uint8_t>> bytes;
  std::vector<FrameFragment> fragments;
};
TestFrame frame(std::uint32_t id, std::size_t n, std::size_t data) {
  TestFrame f;
  for (std::size_t i = 0; i < n; ++i) f.bytes.emplace_back(data, static_cast<std::uint8_t>(id * 16 + i));
  for (std::size_t i = 0; i < n; ++i) {
    FrameFragment fr;
    fr.frame_id = id;
    fr.index = static_cast<std::uint16_t>(i);
    fr.count = static_cast<std::uint16_t>(n);
    fr.data = f.bytes[i];
    f.fragments.push_back(fr);
  }
  return f;
}

struct Sent {
  std::uint32_t frame_id;
  std::uint16_t index;
  std::uint8_t first_byte;
};

TEST(VideoPacer, RefusesBadConfigs) {
  EXPECT_THROW(VideoPacer(PacerConfig{-1, 2400}), std::invalid_argument);
  EXPECT_THROW(VideoPacer(PacerConfig{500, 0}), std::invalid_argument);
  EXPECT_THROW(VideoPacer(PacerConfig{500, 2'000'000}), std::invalid_argument);
  VideoPacer p;
  EXPECT_THROW(p.set_rate_kbps(-5), std::invalid_argument);
}

TEST(VideoPacer, ReleasesAtItsRateAfterABurst) {
  // 800 kbit/s = 100 bytes per ms; fragments of 912 + 88 = 1000 bytes; a bucket of 24 ms = 2400 bytes.
  VideoPacer pacer(PacerConfig{800, 24'000});
  std::vector<Sent> sent;
  const auto send = [&](const FrameFragment& f) { sent.push_back({f.frame_id, f.index, f.data[0]}); };
  {
    const TestFrame f = frame(1, 10, 912);
    pacer.add_frame(f.fragments);
  }  // the pacer holds its own copy
  EXPECT_EQ(pacer.queued_bytes(), 10'000u);
  // At once: the full bucket lets 3 go (2400 -> 1400 -> 400 -> -600: a fragment leaves while tokens >= 0).
  pacer.release(0, send);
  ASSERT_EQ(sent.size(), 3u);
  EXPECT_EQ(sent[2].index, 2);
  EXPECT_EQ(sent[2].first_byte, 16 + 2);  // the copied data
  // 5 ms later 500 bytes more: -600 + 500 < 0, none; at 6 ms 0: one.
  pacer.release(5'000, send);
  EXPECT_EQ(sent.size(), 3u);
  pacer.release(6'000, send);
  EXPECT_EQ(sent.size(), 4u);
  // Then one every 10 ms: the other 6 by 66 ms, not before 65.
  for (std::int64_t t = 7'000; t <= 65'000; t += 1'000) pacer.release(t, send);
  EXPECT_EQ(sent.size(), 9u);
  pacer.release(66'000, send);
  EXPECT_EQ(sent.size(), 10u);
  EXPECT_EQ(pacer.queued_bytes(), 0u);
  EXPECT_EQ(pacer.counts().fragments_sent, 10u);
  EXPECT_EQ(pacer.counts().bytes_sent, 10'000u);
}

TEST(VideoPacer, TheNewestFrameReplacesOneNotBegun) {
  VideoPacer pacer(PacerConfig{80, 10'000});  // 10 bytes per ms; a bucket of one datagram (1200 > 100 bytes)
  std::vector<Sent> sent;
  const auto send = [&](const FrameFragment& f) { sent.push_back({f.frame_id, f.index, f.data[0]}); };
  const TestFrame a = frame(1, 3, 912), b = frame(2, 3, 912), c = frame(3, 3, 912);
  pacer.add_frame(a.fragments);
  pacer.release(0, send);  // 1200 tokens: fragments 0 and 1 of frame 1 (1200 -> 200 -> -800)
  ASSERT_EQ(sent.size(), 2u);
  pacer.add_frame(b.fragments);  // waits behind frame 1
  pacer.add_frame(c.fragments);  // replaces frame 2, which had not begun
  EXPECT_EQ(pacer.counts().frames_replaced, 1u);
  EXPECT_EQ(pacer.queued_bytes(), 4'000u);  // 1 of frame 1, 3 of frame 3
  for (std::int64_t t = 1'000; t <= 1'000'000; t += 5'000) pacer.release(t, send);
  ASSERT_EQ(sent.size(), 6u);
  // Frame 1 is finished (it had begun), then frame 3; frame 2 never left.
  const std::vector<std::uint32_t> ids{sent[0].frame_id, sent[1].frame_id, sent[2].frame_id,
                                       sent[3].frame_id, sent[4].frame_id, sent[5].frame_id};
  EXPECT_EQ(ids, (std::vector<std::uint32_t>{1, 1, 1, 3, 3, 3}));
  EXPECT_EQ(pacer.counts().frames_queued, 3u);
}

TEST(VideoPacer, RateZeroSendsEverythingAtOnce) {
  VideoPacer pacer(PacerConfig{0, 10'000});
  std::size_t sent = 0;
  const TestFrame a = frame(1, 20, 1000);
  pacer.add_frame(a.fragments);
  pacer.release(0, [&](const FrameFragment&) { ++sent; });
  EXPECT_EQ(sent, 20u);
  pacer.add_frame({});  // an empty frame is nothing
  EXPECT_EQ(pacer.counts().frames_queued, 1u);
}

TEST(VideoPacer, AClockThatGoesBackAddsNoTokens) {
  VideoPacer pacer(PacerConfig{800, 12'000});  // a bucket of 1200 bytes
  std::size_t sent = 0;
  const auto count = [&](const FrameFragment&) { ++sent; };
  const TestFrame a = frame(1, 5, 912);
  pacer.add_frame(a.fragments);
  pacer.release(100'000, count);  // 1200 -> 200 -> -800: two
  EXPECT_EQ(sent, 2u);
  pacer.release(50'000, count);  // backwards: nothing added
  EXPECT_EQ(sent, 2u);
  pacer.release(108'000, count);  // 8 ms after 100 ms: -800 + 800 = 0: one
  EXPECT_EQ(sent, 3u);
}

}  // namespace
}  // namespace fogbot::protocol
