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

TEST(FragmentLossMeter, CountsEachFrameOnceAndNoDuplicates) {
  FragmentLossMeter meter;
  // Frame 1 (10 + 2) loses 3 fragments, one arrives twice; frame 2 arrives whole.
  for (std::uint16_t i = 0; i < 9; ++i) meter.on_fragment(fragment(1, i));
  meter.on_fragment(fragment(1, 4));
  for (std::uint16_t i = 0; i < 12; ++i) meter.on_fragment(fragment(2, i));
  // Expected 12 + 12 = 24; received 9 + 12 = 21.
  EXPECT_EQ(meter.feedback(), (CameraFeedback{24, 21}));
  // A late fragment of frame 1 still counts: frame 1 is remembered.
  meter.on_fragment(fragment(1, 11));
  EXPECT_EQ(meter.feedback(), (CameraFeedback{24, 22}));
}

TEST(FragmentLossMeter, ForgottenFramesAndBadIndicesAreNotCounted) {
  FragmentLossMeter meter;
  for (std::uint32_t id = 1; id <= FragmentLossMeter::kFrames + 1; ++id) meter.on_fragment(fragment(id, 0));
  // 33 frames of 12: 396 expected, 33 received. Frame 1 is forgotten (32 remembered): its late
  // fragment is neither expected again nor received.
  EXPECT_EQ(meter.feedback(), (CameraFeedback{396, 33}));
  meter.on_fragment(fragment(1, 1));
  EXPECT_EQ(meter.feedback(), (CameraFeedback{396, 33}));
  meter.on_fragment(fragment(100, 12));  // index past 10 + 2
  meter.on_fragment(fragment(101, 0, 250, 10));  // 260 shards: no such code
  EXPECT_EQ(meter.feedback(), (CameraFeedback{396, 33}));
}

TEST(FragmentLossEstimate, LossFromTheDifferencesOfReports) {
  LossEstimateConfig c;
  c.memory = 0.5;
  FragmentLossEstimate e(c);
  EXPECT_LT(e.loss(), 0.0);
  e.on_feedback({1000, 900});  // the reference only
  EXPECT_LT(e.loss(), 0.0);
  e.on_feedback({1100, 990});  // 100 expected, 90 received: 10 lost
  EXPECT_NEAR(e.loss(), 0.1, 1e-12);
  e.on_feedback({1200, 1090});  // 100, 100: lost sum 10 * 0.5 + 0 = 5; expected 100 * 0.5 + 100 = 150
  EXPECT_NEAR(e.loss(), 5.0 / 150.0, 1e-12);
}

TEST(FragmentLossEstimate, WrapsAndRestartsAndClamps) {
  FragmentLossEstimate e;
  e.on_feedback({0xFFFF'FFF0u, 0xFFFF'FFE0u});
  e.on_feedback({0x10u, 0x0u});  // across the wrap: 32 expected, 32 received
  EXPECT_NEAR(e.loss(), 0.0, 1e-12);
  EXPECT_EQ(e.restarts(), 0u);
  // The server restarted: its counts went back. A new reference, nothing counted.
  e.on_feedback({5, 4});
  EXPECT_EQ(e.restarts(), 1u);
  EXPECT_NEAR(e.loss(), 0.0, 1e-12);
  // A step that received more than it expected (fragments that were in flight) clamps at 0.
  e.on_feedback({5, 5});
  EXPECT_GE(e.loss(), 0.0);
  EXPECT_EQ(e.reports(), 4u);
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
