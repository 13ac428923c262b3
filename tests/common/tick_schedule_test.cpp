#include <gtest/gtest.h>

#include <stdexcept>

#include "common/tick_schedule.hpp"

namespace fogbot {
namespace {

TEST(TickSchedule, DeadlinesAreAbsoluteSoALateTickDoesNotShiftTheNext) {
  TickSchedule s(5'000, 1'000'000);
  EXPECT_EQ(s.next_us(), 1'000'000);
  EXPECT_EQ(s.on_tick(1'000'000), 0);
  EXPECT_EQ(s.next_us(), 1'005'000);
  // Runs 2 ms late: the deadline after it is still start + 2 periods, not now + 1 period.
  EXPECT_EQ(s.on_tick(1'007'000), 2'000);
  EXPECT_EQ(s.next_us(), 1'010'000);
  EXPECT_EQ(s.late_ticks(), 0u);  // 2 ms is under half of the 5 ms period
  EXPECT_EQ(s.on_tick(1'013'000), 3'000);  // 3 ms > 2.5 ms: late
  EXPECT_EQ(s.late_ticks(), 1u);
  EXPECT_EQ(s.max_late_us(), 3'000);
  EXPECT_EQ(s.ticks(), 3u);
}

TEST(TickSchedule, AnEarlyTickCountsNoLateness) {
  TickSchedule s(20'000, 0);
  EXPECT_EQ(s.on_tick(-500), 0);
  EXPECT_EQ(s.next_us(), 20'000);
}

TEST(TickSchedule, AfterAStallItResynchronisesInsteadOfBursting) {
  TickSchedule s(5'000, 0, 10);
  s.on_tick(0);
  // 10 periods behind after the tick (0 + 5 ms deadline, run at 55 ms: 50 ms = 10 periods): no resync.
  s.on_tick(55'000);
  EXPECT_EQ(s.next_us(), 10'000);
  EXPECT_EQ(s.resyncs(), 0u);
  // 200 ms stall: the next deadline is one period from now, and the missed ticks are not run.
  s.on_tick(260'000);
  EXPECT_EQ(s.next_us(), 265'000);
  EXPECT_EQ(s.resyncs(), 1u);
}

TEST(TickSchedule, RefusesANonPositivePeriod) {
  EXPECT_THROW(TickSchedule(0, 0), std::invalid_argument);
  EXPECT_THROW(TickSchedule(-5, 0), std::invalid_argument);
  EXPECT_THROW(TickSchedule(5, 0, 0), std::invalid_argument);
}

}  // namespace
}  // namespace fogbot
