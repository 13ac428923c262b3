// tick() must not allocate (no allocation in the 200 Hz loop; Drake's LimitMalloc idea, docs/references.md).
// This binary replaces global operator new with a counting one.

#include <gtest/gtest.h>

#include "edge_agent/core/command_unit.hpp"
#include "tests/common/allocation_counter.hpp"
#include "tests/edge_agent/core/harness.hpp"

namespace fogbot::edge {
namespace {

TEST(NoAllocation, TickAndHandlersDoNotAllocate) {
  if (!fogbot::test::kCountingAllocations) GTEST_SKIP() << "allocation counting is disabled under ASan";
  CommandUnit unit{EdgeConfig{}};
  uint64_t seq = 0;
  const uint64_t before = fogbot::test::allocations();
  int64_t now = 0;
  // 10 s of every path: drive, stale, duplicate, stop, e-stop, link loss, arm and mode requests
  // (copies included).
  for (int i = 0; i < 2000; ++i, now += 5000) {
    if (i % 4 == 0) unit.on_drive(test::drive(Source::teleop, ++seq, now, 0.4F), now);
    if (i % 50 == 0) unit.on_drive(test::drive(Source::pickup, seq, now, 0.2F), now);
    if (i % 7 == 0) unit.on_drive(test::drive(Source::teleop, seq, now, 0.4F), now);  // duplicate
    if (i % 13 == 0) unit.on_drive(test::drive(Source::teleop, ++seq, now - 900000, 0.4F, true, 100), now);
    if (i % 100 == 0) unit.on_arm(ArmRequest::grasp, static_cast<uint64_t>(i / 200));
    if (i % 300 == 0) unit.on_mode(ModeRequest::start_pickup, static_cast<uint64_t>(i / 600), now - 1000, now);
    if (i % 450 == 0) unit.on_mode(ModeRequest::cancel_pickup, static_cast<uint64_t>(i), now, now);
    if (i == 600) unit.on_stop(Source::teleop, ++seq, now);
    if (i == 900) unit.on_estop(now);
    if (i == 1000) unit.on_estop_release(now);
    if (i == 1300) unit.on_link_state(false, now);
    if (i == 1400) unit.on_link_state(true, now);
    const TickOutput out = unit.tick(now);
    (void)out;
  }
  const uint64_t after = fogbot::test::allocations();
  // Zero allocations in 2000 ticks and ~950 handler calls.
  EXPECT_EQ(after - before, 0U);
  // The counter itself works: one allocation here is seen.
  auto* probe = new int(3);
  EXPECT_EQ(fogbot::test::allocations() - after, 1U);
  delete probe;
}

}  // namespace
}  // namespace fogbot::edge
