#include "edge_agent/core/sequence_tracker.hpp"

#include <gtest/gtest.h>

namespace fogbot::edge {
namespace {

TEST(SequenceTracker, InOrderIsFreshWithoutLoss) {
  SequenceTracker tracker;
  for (uint64_t seq = 1; seq <= 10; ++seq) EXPECT_EQ(tracker.record(seq), SeqVerdict::fresh);
  // 1..10 contiguous: no gaps, newest 10, last gap 1.
  EXPECT_EQ(tracker.lost(), 0U);
  EXPECT_EQ(tracker.newest(), 10U);
  EXPECT_EQ(tracker.last_gap(), 1U);
}

TEST(SequenceTracker, GapCountsLostAndLateFillTakesItBack) {
  SequenceTracker tracker;
  tracker.record(1);
  tracker.record(5);  // 2, 3, 4 missing: lost = 3
  EXPECT_EQ(tracker.lost(), 3U);
  EXPECT_EQ(tracker.last_gap(), 4U);
  EXPECT_EQ(tracker.record(3), SeqVerdict::reordered);  // 3 arrives late: lost 2, reordered 1
  EXPECT_EQ(tracker.lost(), 2U);
  EXPECT_EQ(tracker.reordered(), 1U);
}

TEST(SequenceTracker, RepeatIsDuplicateEvenAfterNewer) {
  SequenceTracker tracker;
  tracker.record(7);
  EXPECT_EQ(tracker.record(7), SeqVerdict::duplicated);
  tracker.record(8);
  tracker.record(6);  // late, not seen: reordered
  EXPECT_EQ(tracker.record(6), SeqVerdict::duplicated);  // now seen: duplicate
  EXPECT_EQ(tracker.record(7), SeqVerdict::duplicated);
  EXPECT_EQ(tracker.duplicated(), 3U);
  EXPECT_EQ(tracker.reordered(), 1U);
}

TEST(SequenceTracker, TooOldIsReordered) {
  SequenceTracker tracker;
  tracker.record(100);
  tracker.record(200);  // 101..199 missing: lost 99; bitmap reset (gap >= 64)
  EXPECT_EQ(tracker.lost(), 99U);
  // 200 - 100 = 100 >= 64: outside the bitmap, so it cannot be told from a duplicate: reordered.
  EXPECT_EQ(tracker.record(100), SeqVerdict::reordered);
  EXPECT_EQ(tracker.reordered(), 1U);
}

TEST(SequenceTracker, UncountedRecordLeavesCountersAlone) {
  SequenceTracker tracker;
  tracker.record(1);
  EXPECT_EQ(tracker.record(3, false), SeqVerdict::fresh);  // gap of 1 not counted
  EXPECT_EQ(tracker.record(3, false), SeqVerdict::duplicated);
  EXPECT_EQ(tracker.lost(), 0U);
  EXPECT_EQ(tracker.duplicated(), 0U);
}

TEST(SequenceTracker, HugeJumpSaturatesLostCounter) {
  SequenceTracker tracker;
  tracker.record(0);
  tracker.record(UINT64_MAX);  // gap - 1 = 2^64 - 2: fits exactly
  EXPECT_EQ(tracker.lost(), UINT64_MAX - 1);
  EXPECT_EQ(tracker.record(UINT64_MAX), SeqVerdict::duplicated);
}

TEST(SequenceTracker, ResolvesBurstsWhenSlotsLeaveTheBitmap) {
  SequenceTracker tracker;
  // Seqs 1..200 except 50, 51 (a burst of 2) and 100 (a burst of 1); 120 arrives late (reordered).
  for (uint64_t seq = 1; seq <= 200; ++seq) {
    if (seq == 50 || seq == 51 || seq == 100 || seq == 120) continue;
    tracker.record(seq);
    if (seq == 125) tracker.record(120);
  }
  // Slots leave the 64-bit bitmap once 64 newer slots exist: 200 - 64 = 136 slots resolved.
  // Among them 2 bursts holding 3 losses; the late 120 was filled in time and is not a loss.
  EXPECT_EQ(tracker.resolved_slots(), 136U);
  EXPECT_EQ(tracker.resolved_bursts(), 2U);
  EXPECT_EQ(tracker.resolved_burst_losses(), 3U);
}

TEST(SequenceTracker, OutageIsNotABurst) {
  SequenceTracker tracker(16);
  for (uint64_t seq = 1; seq <= 100; ++seq) tracker.record(seq);
  for (uint64_t seq = 201; seq <= 400; ++seq) tracker.record(seq);  // 101..200 missing: 100 > 16
  // Resolved: all slots up to 400 - 64 = 336; the 100-slot run is an outage, counted nowhere.
  EXPECT_EQ(tracker.resolved_bursts(), 0U);
  EXPECT_EQ(tracker.resolved_slots(), 336U - 100U);
  EXPECT_EQ(tracker.lost(), 100U);  // but the plain loss counter still says 100
}

// The same 100-slot run with the limit raised to 128 (a 200 Hz source: 100 slots = 500 ms) is a burst.
TEST(SequenceTracker, RaisedLimitCountsALongRunAsABurst) {
  SequenceTracker tracker(16);
  tracker.set_max_burst(128);
  for (uint64_t seq = 1; seq <= 100; ++seq) tracker.record(seq);
  for (uint64_t seq = 201; seq <= 400; ++seq) tracker.record(seq);
  EXPECT_EQ(tracker.resolved_bursts(), 1U);
  EXPECT_EQ(tracker.resolved_burst_losses(), 100U);
  EXPECT_EQ(tracker.resolved_slots(), 336U);
}

}  // namespace
}  // namespace fogbot::edge
