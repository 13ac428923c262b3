// ThreadPriority: parsing, and that each class reaches the kernel for the calling thread only.
// Lowering a thread's own priority needs no privilege, so these run as any user.
#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstring>
#include <thread>

#include "server/vision/thread_priority.hpp"

namespace fogbot::server::vision {
namespace {

struct Observed {
  bool applied = false;
  int policy = -1;
  int nice = -100;
};

// Applies `priority` on a fresh thread and reads back what the kernel holds for that thread.
Observed apply_on_a_thread(ThreadPriority priority) {
  Observed seen;
  std::thread([&] {
    seen.applied = apply_to_this_thread(priority);
    seen.policy = sched_getscheduler(0);
    seen.nice = getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
  }).join();
  return seen;
}

TEST(ThreadPriority, NamesRoundTrip) {
  for (const auto p : {ThreadPriority::normal, ThreadPriority::low, ThreadPriority::idle}) {
    EXPECT_EQ(parse_thread_priority(to_string(p)), p);
  }
}

TEST(ThreadPriority, RefusesUnknownNames) {
  EXPECT_FALSE(parse_thread_priority("").has_value());
  EXPECT_FALSE(parse_thread_priority("IDLE").has_value());
  EXPECT_FALSE(parse_thread_priority("realtime").has_value());
  EXPECT_FALSE(parse_thread_priority("idle ").has_value());
}

TEST(ThreadPriority, IdleUsesSchedIdle) {
  const Observed seen = apply_on_a_thread(ThreadPriority::idle);
  EXPECT_TRUE(seen.applied);
  EXPECT_EQ(seen.policy, SCHED_IDLE);
}

TEST(ThreadPriority, LowUsesSchedBatchAtNice19) {
  const Observed seen = apply_on_a_thread(ThreadPriority::low);
  EXPECT_TRUE(seen.applied);
  EXPECT_EQ(seen.policy, SCHED_BATCH);
  EXPECT_EQ(seen.nice, 19);
}

TEST(ThreadPriority, NormalChangesNothingAndOnlyTheCallingThreadChanges) {
  const int policy_before = sched_getscheduler(0);
  const int nice_before = getpriority(PRIO_PROCESS, static_cast<id_t>(gettid()));
  const Observed seen = apply_on_a_thread(ThreadPriority::normal);
  EXPECT_TRUE(seen.applied);
  EXPECT_EQ(seen.policy, policy_before);
  apply_on_a_thread(ThreadPriority::idle);
  apply_on_a_thread(ThreadPriority::low);
  // The test's own thread kept its class and nice value (Linux scheduling is per thread).
  EXPECT_EQ(sched_getscheduler(0), policy_before);
  EXPECT_EQ(getpriority(PRIO_PROCESS, static_cast<id_t>(gettid())), nice_before);
}

TEST(ThreadPriority, NamesTheThreadTruncatedTo15Characters) {
  char name[32] = {};
  std::thread([&] {
    name_this_thread("fogbot-a-very-long-thread-name");
    pthread_getname_np(pthread_self(), name, sizeof name);
  }).join();
  EXPECT_STREQ(name, "fogbot-a-very-l");  // 15 characters and the terminator: the kernel's limit
}

}  // namespace
}  // namespace fogbot::server::vision
