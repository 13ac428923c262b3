#include "edge_agent/box_clear_record.hpp"

#include <gtest/gtest.h>

namespace fogbot::edge {
namespace {

constexpr std::int64_t kStepUs = 5000;

TEST(BoxClearRecord, NothingBeforeTheBoxLeavesItsSupport) {
  BoxClearRecord record;
  record.on_step(0, 0, 1'000'000);
  EXPECT_DOUBLE_EQ(record.longest_s(), 0);
  EXPECT_FALSE(record.longest_start_us().has_value());
}

TEST(BoxClearRecord, AnIntervalUnderWayHoldsTheRecordFromItsStart) {
  BoxClearRecord record;
  // The box leaves the table 2 ms into the step ending at 10.005 s: clear for 3 ms, so the
  // interval began at 10.005 - 0.003 = 10.002 s.
  std::int64_t now = 10'005'000;
  record.on_step(0.003, 0.003, now);
  EXPECT_EQ(record.longest_start_us(), 10'002'000);
  double clear = 0.003;
  for (int i = 0; i < 400; ++i) {  // 2 s more of 5 ms steps
    now += kStepUs;
    clear += 0.005;
    record.on_step(clear, clear, now);
  }
  EXPECT_NEAR(record.longest_s(), 2.003, 1e-9);
  EXPECT_EQ(record.longest_start_us(), 10'002'000);
}

TEST(BoxClearRecord, AShorterLaterIntervalLeavesTheRecord) {
  BoxClearRecord record;
  record.on_step(0.5, 0.5, 1'500'000);  // clear since 1.0 s
  record.on_step(0, 0.5, 1'505'000);    // back on its support
  record.on_step(0.2, 0.5, 3'200'000);  // clear since 3.0 s, but only 0.2 s
  EXPECT_DOUBLE_EQ(record.longest_s(), 0.5);
  EXPECT_EQ(record.longest_start_us(), 1'000'000);
  // It grows past the old record: now it holds it, from 3.0 s.
  record.on_step(0.6, 0.6, 3'600'000);
  EXPECT_DOUBLE_EQ(record.longest_s(), 0.6);
  EXPECT_EQ(record.longest_start_us(), 3'000'000);
}

TEST(BoxClearRecord, AnIntervalThatEndsWithinAStepKeepsItsRecord) {
  BoxClearRecord record;
  record.on_step(1.0, 1.0, 2'000'000);  // clear since 1.0 s
  // Within the next step it stays clear 2 ms longer (the world's record: 1.002 s), touches the
  // table and leaves it again (clear for 1 ms at the step's end): the record is the first interval's.
  record.on_step(0.001, 1.002, 2'005'000);
  EXPECT_DOUBLE_EQ(record.longest_s(), 1.002);
  EXPECT_EQ(record.longest_start_us(), 1'000'000);
  // And the new interval is tracked from 2.004 s.
  record.on_step(1.5, 1.5, 3'504'000);
  EXPECT_EQ(record.longest_start_us(), 2'004'000);
}

}  // namespace
}  // namespace fogbot::edge
