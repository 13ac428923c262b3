// tick() must not allocate (no allocation in the 200 Hz loop; Drake's LimitMalloc idea, docs/references.md).
// This binary replaces global operator new with a counting one.

#include <gtest/gtest.h>

// GCC 12 inlines the replacement operators below into new/delete pairs and then warns that free()
// receives a pointer "from operator new" (-Wmismatched-new-delete). Here both sides are malloc/free
// on purpose, for the whole file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#endif

#include <atomic>
#include <cstdlib>
#include <new>

#include "edge_agent/core/command_unit.hpp"
#include "tests/edge_agent/core/harness.hpp"

namespace {
std::atomic<uint64_t> g_allocations{0};
}  // namespace

// AddressSanitizer owns operator new (libraries loaded before this binary resolve to its version),
// so under ASan the counter is not installed and the test is skipped.
#if defined(__SANITIZE_ADDRESS__)
#define FOGBOT_COUNT_ALLOCATIONS 0
#else
#define FOGBOT_COUNT_ALLOCATIONS 1
#endif

#if FOGBOT_COUNT_ALLOCATIONS
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#endif  // FOGBOT_COUNT_ALLOCATIONS

namespace fogbot::edge {
namespace {

TEST(NoAllocation, TickAndHandlersDoNotAllocate) {
  if (!FOGBOT_COUNT_ALLOCATIONS) GTEST_SKIP() << "allocation counting is disabled under ASan";
  CommandUnit unit{EdgeConfig{}};
  uint64_t seq = 0;
  const uint64_t before = g_allocations.load();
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
  const uint64_t after = g_allocations.load();
  // Zero allocations in 2000 ticks and ~950 handler calls.
  EXPECT_EQ(after - before, 0U);
  // The counter itself works: one allocation here is seen.
  auto* probe = new int(3);
  EXPECT_EQ(g_allocations.load() - after, 1U);
  delete probe;
}

}  // namespace
}  // namespace fogbot::edge
