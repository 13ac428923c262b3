#include "protocol/stream_rate.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace fogbot::protocol {
namespace {

CameraFeedback with_rate(std::uint32_t bytes, std::uint32_t queue_delay_us) {
  return CameraFeedback{0, 0, 0, StreamRateReport{bytes, queue_delay_us}};
}

TEST(StreamRateMeter, CountsBytesAndTheDelayAboveItsRecentMinimum) {
  StreamRateMeter meter;
  EXPECT_EQ(meter.report(), (StreamRateReport{0, 0}));  // nothing yet
  // The sender's clock is 1 s ahead: delays are -1 s + 20 ms; only their changes count.
  meter.on_datagram(1000, 1'000'000, 20'000);
  meter.on_datagram(500, 1'010'000, 35'000);  // 5 ms more: the interval's minimum stays -980 ms
  EXPECT_EQ(meter.report(), (StreamRateReport{1500, 0}));
  // Next interval: the lowest delay 50 ms above the baseline, a queue of 50 ms.
  meter.on_datagram(1000, 1'300'000, 370'000);
  meter.on_datagram(1000, 1'310'000, 390'000);
  EXPECT_EQ(meter.report(), (StreamRateReport{3500, 50'000}));
  // An interval without datagrams repeats the last delay.
  EXPECT_EQ(meter.report(), (StreamRateReport{3500, 50'000}));
}

TEST(StreamRateMeter, TheBaselineForgetsAfterItsWindow) {
  StreamRateMeter meter;
  meter.on_datagram(100, 0, 10'000);  // 10 ms: the lowest delay, in the first interval
  EXPECT_EQ(meter.report().queue_delay_us, 0u);
  // 40 intervals at 30 ms: the first 39 see the 10 ms minimum (20 ms of queue), the 40th pushes it out.
  for (std::size_t i = 0; i < StreamRateMeter::kBaseIntervals - 1; ++i) {
    meter.on_datagram(100, 0, 30'000);
    EXPECT_EQ(meter.report().queue_delay_us, 20'000u) << i;
  }
  meter.on_datagram(100, 0, 30'000);
  EXPECT_EQ(meter.report().queue_delay_us, 0u);
}

TEST(StreamRateMeter, BytesWrapLikeTheWire) {
  StreamRateMeter meter;
  meter.on_datagram(4'000'000'000u, 0, 0);
  meter.on_datagram(400'000'000u, 0, 0);
  // 4.4e9 modulo 2^32 = 4.4e9 - 4'294'967'296 = 105'032'704
  EXPECT_EQ(meter.report().bytes_received, 105'032'704u);
}

TEST(RateController, RefusesBadConfigs) {
  const auto refused = [](auto change) {
    RateControlConfig c;
    change(c);
    EXPECT_THROW(RateController{c}, std::invalid_argument);
  };
  refused([](RateControlConfig& c) { c.min_kbps = 0; });
  refused([](RateControlConfig& c) { c.max_kbps = 10; });
  refused([](RateControlConfig& c) { c.start_kbps = 30000; });
  refused([](RateControlConfig& c) { c.overuse_delay_us = 0; });
  refused([](RateControlConfig& c) { c.overuse_reports = 0; });
  refused([](RateControlConfig& c) { c.decrease = 1; });
  refused([](RateControlConfig& c) { c.increase = 1; });
  refused([](RateControlConfig& c) { c.app_limited_share = 1.5; });
  EXPECT_NO_THROW(RateController{RateControlConfig{}});
}

TEST(RateController, GrowsWhileTheDelayIsFlatAndTheRateIsUsed) {
  RateControlConfig config;
  config.start_kbps = 500;
  RateController rc(config);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 500);
  rc.on_feedback(with_rate(0, 0), 0, 500);  // the first report only sets the reference
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 500);
  EXPECT_LT(rc.received_kbps(), 0);
  // 15'625 bytes in 250 ms = 500 kbit/s arrived, no queue: x 1.05 = 525.
  rc.on_feedback(with_rate(15'625, 0), 250'000, 500);
  EXPECT_DOUBLE_EQ(rc.received_kbps(), 500);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 525);
  // The stream sent 200 kbit/s, under 0.6 x 525: limited by its frames, the rate stays.
  rc.on_feedback(with_rate(15'625 + 6'250, 0), 500'000, 200);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 525);
  // A report without the rate tail (an older server) changes nothing.
  rc.on_feedback(CameraFeedback{}, 750'000, 525);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 525);
}

TEST(RateController, OnAQueueFallsBelowWhatArrivedThenWaits) {
  RateControlConfig config;
  config.start_kbps = 2000;
  RateController rc(config);
  rc.on_feedback(with_rate(0, 0), 0, 2000);
  // 31'250 bytes in 250 ms = 1000 kbit/s arrived with a 60 ms queue: once is jitter, not yet a queue.
  rc.on_feedback(with_rate(31'250, 60'000), 250'000, 2000);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 2000);
  // A second report over 25 ms: (0.85 - 0.06 to drain the 60 ms in a second) x 1000 = 790.
  rc.on_feedback(with_rate(62'500, 60'000), 500'000, 2000);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  EXPECT_EQ(rc.decreases(), 1u);
  // Two reports of hold: the queue is still draining, no second decrease.
  rc.on_feedback(with_rate(93'750, 50'000), 750'000, 850);
  rc.on_feedback(with_rate(125'000, 45'000), 1'000'000, 850);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  // Still a queue after the hold, twice: down again, never above the rate it had: (0.85 - 0.045) x
  // 1000 = 805 > 790, so 790; with 1000 kbit/s arriving and a 300 ms queue, (0.85 - 0.3) x 1000 = 550.
  rc.on_feedback(with_rate(156'250, 45'000), 1'250'000, 850);
  rc.on_feedback(with_rate(187'500, 45'000), 1'500'000, 850);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  EXPECT_EQ(rc.decreases(), 2u);
  // Between half the threshold (12.5 ms) and the threshold (25 ms): neither up nor down.
  rc.on_feedback(with_rate(218'750, 20'000), 1'750'000, 850);
  rc.on_feedback(with_rate(250'000, 20'000), 2'000'000, 850);
  rc.on_feedback(with_rate(281'250, 20'000), 2'250'000, 850);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 790);
  // Over, then under, then over: no two in a row, no decrease.
  rc.on_feedback(with_rate(312'500, 30'000), 2'500'000, 850);
  rc.on_feedback(with_rate(343'750, 15'000), 2'750'000, 850);
  rc.on_feedback(with_rate(375'000, 30'000), 3'000'000, 850);
  EXPECT_EQ(rc.decreases(), 2u);
  // A long queue of 300 ms, the second report in a row over 25 ms: (0.85 - 0.3) x 1000 = 550.
  rc.on_feedback(with_rate(406'250, 300'000), 3'250'000, 790);
  rc.on_feedback(with_rate(437'500, 300'000), 3'500'000, 790);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 550);
}

TEST(RateController, StaysWithinItsBoundsAndIgnoresReportsOutOfOrder) {
  RateControlConfig config;
  config.min_kbps = 100;
  config.max_kbps = 600;
  config.start_kbps = 500;
  RateController rc(config);
  rc.on_feedback(with_rate(0, 0), 0, 500);
  // Nothing arrived and a long queue, twice: the floor, not 0.
  rc.on_feedback(with_rate(0, 200'000), 250'000, 500);
  rc.on_feedback(with_rate(0, 200'000), 500'000, 500);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 100);
  // A report older than the last one measures nothing and changes nothing.
  rc.on_feedback(with_rate(10'000, 0), 400'000, 500);
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 100);
  // Growth stops at the ceiling.
  std::uint32_t bytes = 10'000;
  for (int i = 1; i <= 60; ++i) {
    bytes += 20'000;
    rc.on_feedback(with_rate(bytes, 0), 400'000 + 250'000 * i, 1e6);
  }
  EXPECT_DOUBLE_EQ(rc.target_kbps(), 600);
}

TEST(JpegQuality, FollowsTheFramesShareOfTheRate) {
  const QualityConfig q{20, 60};
  // 600 kbit/s at 15 Hz: 5000 bytes a frame. 7000 > 1.2 x 5000: down 10.
  EXPECT_EQ(next_jpeg_quality(60, 7000, 600, 15, q), 50);
  EXPECT_EQ(next_jpeg_quality(60, 5500, 600, 15, q), 60);  // within the band
  EXPECT_EQ(next_jpeg_quality(40, 2000, 600, 15, q), 45);  // 2000 < 0.6 x 5000: up 5
  EXPECT_EQ(next_jpeg_quality(58, 2000, 600, 15, q), 60);  // not above the configured quality
  EXPECT_EQ(next_jpeg_quality(25, 90'000, 600, 15, q), 20);  // not below the floor
  EXPECT_EQ(next_jpeg_quality(70, 2000, 0, 15, q), 60);      // no rate: only the bounds
  EXPECT_THROW((QualityConfig{0, 60}.validate()), std::invalid_argument);
  EXPECT_THROW((QualityConfig{50, 40}.validate()), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::protocol
