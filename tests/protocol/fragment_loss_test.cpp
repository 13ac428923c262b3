#include <gtest/gtest.h>

#include <stdexcept>

#include "protocol/fragment_loss.hpp"

namespace fogbot::protocol {
namespace {

FrameFragment fragment(std::uint32_t frame_id, std::uint16_t index, std::uint16_t count = 10, std::uint8_t parity = 2) {
  FrameFragment f;
  f.frame_id = frame_id;
  f.index = index;
  f.count = count;
  f.parity = parity;
  return f;
}

TEST(FragmentLossMeter, SettlesTheOldestFrameWithItsLossAndRuns) {
  FragmentLossMeter meter;
  // Frame 1 (10 + 2) loses fragments 3, 4 and 9: 3 lost in 2 runs; fragment 5 arrives twice.
  for (std::uint16_t i = 0; i < 12; ++i) {
    if (i != 3 && i != 4 && i != 9) meter.on_fragment(fragment(1, i));
  }
  meter.on_fragment(fragment(1, 5));
  // Nothing is settled while frame 1 waits.
  EXPECT_EQ(meter.feedback(), (CameraFeedback{0, 0, 0, {}}));
  // kFrames newer frames: the last one settles frame 1.
  for (std::uint32_t id = 2; id <= FragmentLossMeter::kFrames + 1; ++id) {
    for (std::uint16_t i = 0; i < 12; ++i) meter.on_fragment(fragment(id, i));
  }
  EXPECT_EQ(meter.feedback(), (CameraFeedback{12, 3, 2, {}}));
  // Frame 1 is settled: a late fragment of it changes nothing.
  meter.on_fragment(fragment(1, 3));
  EXPECT_EQ(meter.feedback(), (CameraFeedback{12, 3, 2, {}}));
}

TEST(FragmentLossMeter, ReorderedFramesWaitAndBadIndicesAreNotCounted) {
  FragmentLossMeter meter;
  // Frame 3 starts before frame 2: both wait, each is settled in turn with its own losses.
  meter.on_fragment(fragment(3, 0, 1, 1));
  meter.on_fragment(fragment(2, 0, 1, 1));
  meter.on_fragment(fragment(2, 1, 1, 1));
  meter.on_fragment(fragment(100, 12));       // index past 10 + 2
  meter.on_fragment(fragment(101, 0, 250, 10));  // 260 shards: no such code
  for (std::uint32_t id = 4; id < 4 + FragmentLossMeter::kFrames - 1; ++id) meter.on_fragment(fragment(id, 0, 1, 0));
  // 17 frames seen, 16 places: frame 2 (2 of 2) is settled first, then frame 3 (1 of 2, one run).
  EXPECT_EQ(meter.feedback(), (CameraFeedback{2, 0, 0, {}}));
  meter.on_fragment(fragment(40, 0, 1, 0));
  EXPECT_EQ(meter.feedback(), (CameraFeedback{4, 1, 1, {}}));
}

TEST(FragmentLossMeter, ASenderCountingAfreshIsHeard) {
  FragmentLossMeter meter;
  for (std::uint32_t id = 5000; id < 5000 + 2 * FragmentLossMeter::kFrames; ++id) meter.on_fragment(fragment(id, 0, 1, 0));
  const auto before = meter.feedback();
  // The edge restarted: frame ids start at 1 again, far behind the horizon, and are counted.
  for (std::uint32_t id = 1; id <= FragmentLossMeter::kFrames + 1; ++id) meter.on_fragment(fragment(id, 0, 1, 0));
  EXPECT_EQ(meter.feedback().fragments_expected, before.fragments_expected + 1);  // frame 1, settled by 17
}

TEST(FragmentLossEstimate, LossAndBurstFromTheDifferencesOfReports) {
  LossEstimateConfig c;
  c.memory = 0.5;
  FragmentLossEstimate e(c);
  EXPECT_LT(e.loss(), 0.0);
  EXPECT_LT(e.mean_burst(), 0.0);
  e.on_feedback({1000, 100, 50, {}});  // the reference only
  EXPECT_LT(e.loss(), 0.0);
  e.on_feedback({1100, 110, 53, {}});  // 100 expected, 10 lost in 3 runs
  EXPECT_NEAR(e.loss(), 0.1, 1e-12);
  EXPECT_NEAR(e.mean_burst(), 10.0 / 3.0, 1e-12);
  // 100 expected, none lost: lost sum 10 * 0.5 = 5; expected 100 * 0.5 + 100 = 150; runs 1.5.
  e.on_feedback({1200, 110, 53, {}});
  EXPECT_NEAR(e.loss(), 5.0 / 150.0, 1e-12);
  EXPECT_NEAR(e.mean_burst(), 5.0 / 1.5, 1e-12);
}

TEST(FragmentLossEstimate, WrapsRestartsAndImpossibleSteps) {
  FragmentLossEstimate e;
  e.on_feedback({0xFFFF'FFF0u, 0xFFFF'FFFFu, 7, {}});
  e.on_feedback({0x10u, 0x1u, 8, {}});  // across the wrap: 32 expected, 2 lost, 1 run
  EXPECT_NEAR(e.loss(), 2.0 / 32.0, 1e-12);
  EXPECT_EQ(e.restarts(), 0u);
  // The server restarted: its counts went back. A new reference, nothing counted.
  e.on_feedback({5, 0, 0, {}});
  EXPECT_EQ(e.restarts(), 1u);
  EXPECT_NEAR(e.loss(), 2.0 / 32.0, 1e-12);
  e.on_feedback({10, 6, 0, {}});  // 6 lost of 5 expected: impossible, a new reference
  e.on_feedback({20, 7, 3, {}});  // 3 runs of 1 lost: impossible
  EXPECT_EQ(e.restarts(), 3u);
  EXPECT_EQ(e.reports(), 5u);
}

TEST(FragmentLossEstimate, BadConfigRejected) {
  LossEstimateConfig c;
  c.memory = 1.0;
  EXPECT_THROW(FragmentLossEstimate{c}, std::invalid_argument);
  c.memory = 0.9;
  c.max_step = 0;
  EXPECT_THROW(FragmentLossEstimate{c}, std::invalid_argument);
}

}  // namespace
}  // namespace fogbot::protocol
