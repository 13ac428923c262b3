// ThreadPriority: parsing, and that each class reaches the kernel for the calling thread only.
// Lowering a thread's own priority needs no privilege, so those run as any user. NetPriority's
// realtime needs root, CAP_SYS_NICE or an RLIMIT_RTPRIO: its tests take whichever branch the machine
// allows, and force the refusal by dropping CAP_SYS_NICE on one thread.
#include <gtest/gtest.h>

#include <linux/capability.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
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

// sched_getscheduler() ORs SCHED_RESET_ON_FORK into the policy it returns.
int policy_of_this_thread() { return sched_getscheduler(0) & ~SCHED_RESET_ON_FORK; }

int priority_of_this_thread() {
  sched_param param{};
  sched_getparam(0, &param);
  return param.sched_priority;
}

struct RealtimeObserved {
  int policy_before = -1, priority_before = -1;
  bool applied = false;
  int policy = -1, priority = -1;
  int child_policy = -1;  // of a thread started after the call
  int restore_result = -1, policy_restored = -1;
};

// Applies realtime on a fresh thread (so nothing leaks into the test's own thread), reads back what
// the kernel holds, starts a child thread, and puts the thread back at SCHED_OTHER.
RealtimeObserved apply_realtime_on_a_thread(int priority, bool drop_sys_nice = false) {
  RealtimeObserved seen;
  std::thread([&] {
    if (drop_sys_nice) {
      // Capabilities are per thread: capset(2) with pid 0 changes only this one.
      __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
      __user_cap_data_struct data[2] = {};
      ASSERT_EQ(syscall(SYS_capget, &header, data), 0);
      data[CAP_SYS_NICE / 32].effective &= ~(1U << (CAP_SYS_NICE % 32));
      ASSERT_EQ(syscall(SYS_capset, &header, data), 0);
    }
    seen.policy_before = policy_of_this_thread();
    seen.priority_before = priority_of_this_thread();
    seen.applied = apply_realtime_to_this_thread(priority);
    seen.policy = policy_of_this_thread();
    seen.priority = priority_of_this_thread();
    std::thread([&] { seen.child_policy = policy_of_this_thread(); }).join();
    // Keeps SCHED_RESET_ON_FORK, which a thread without CAP_SYS_NICE may not clear.
    const sched_param zero{0};
    seen.restore_result = sched_setscheduler(0, SCHED_OTHER | SCHED_RESET_ON_FORK, &zero);
    seen.policy_restored = policy_of_this_thread();
  }).join();
  return seen;
}

TEST(NetPriority, NamesRoundTrip) {
  for (const auto p : {NetPriority::normal, NetPriority::realtime}) {
    EXPECT_EQ(parse_net_priority(to_string(p)), p);
  }
  EXPECT_STREQ(to_string(NetPriority::realtime), "realtime");
}

TEST(NetPriority, RefusesUnknownNames) {
  EXPECT_FALSE(parse_net_priority("").has_value());
  EXPECT_FALSE(parse_net_priority("REALTIME").has_value());
  EXPECT_FALSE(parse_net_priority("fifo").has_value());
  EXPECT_FALSE(parse_net_priority("idle").has_value());  // a background class, not the network thread's
  EXPECT_FALSE(parse_net_priority("realtime ").has_value());
}

// --worker-priority parses with parse_thread_priority, which has no real-time class to give.
TEST(NetPriority, RealtimeIsNotAWorkerPriority) {
  EXPECT_TRUE(parse_net_priority("realtime").has_value());
  EXPECT_FALSE(parse_thread_priority("realtime").has_value());
}

TEST(NetPriority, RealtimeIsAppliedOrChangesNothing) {
  const int own_policy = policy_of_this_thread();
  const RealtimeObserved seen = apply_realtime_on_a_thread(kNetRealtimePriority);
  ASSERT_NE(seen.policy_before, SCHED_FIFO);
  ::testing::Test::RecordProperty("realtime_applied", seen.applied ? "yes" : "no");  // which branch ran
  if (seen.applied) {
    EXPECT_EQ(seen.policy, SCHED_FIFO);
    EXPECT_EQ(seen.priority, kNetRealtimePriority);
    // SCHED_RESET_ON_FORK: a thread it starts (fogbot-det-init) does not inherit the class.
    EXPECT_EQ(seen.child_policy, SCHED_OTHER);
    EXPECT_EQ(seen.restore_result, 0);
    EXPECT_EQ(seen.policy_restored, SCHED_OTHER);
  } else {
    EXPECT_EQ(seen.policy, seen.policy_before);
    EXPECT_EQ(seen.priority, seen.priority_before);
  }
  // The test's own thread never changed class.
  EXPECT_EQ(policy_of_this_thread(), own_policy);
}

TEST(NetPriority, RefusedWithoutCapSysNiceAndChangesNothing) {
  // Without CAP_SYS_NICE the kernel allows SCHED_FIFO up to the soft RLIMIT_RTPRIO; 0 refuses it.
  // Limits are per process and ctest runs each test in a process of its own; restored below.
  rlimit saved{};
  ASSERT_EQ(getrlimit(RLIMIT_RTPRIO, &saved), 0);
  rlimit none = saved;
  none.rlim_cur = 0;
  ASSERT_EQ(setrlimit(RLIMIT_RTPRIO, &none), 0);
  const RealtimeObserved seen = apply_realtime_on_a_thread(kNetRealtimePriority, /*drop_sys_nice=*/true);
  ASSERT_EQ(setrlimit(RLIMIT_RTPRIO, &saved), 0);
  EXPECT_FALSE(seen.applied);
  EXPECT_EQ(seen.policy, seen.policy_before);
  EXPECT_EQ(seen.priority, seen.priority_before);
}

TEST(NetPriority, OutOfRangePrioritiesAreRefusedAndChangeNothing) {
  for (const int priority : {0, 100, -1}) {  // SCHED_FIFO takes 1..99 (sched_get_priority_min/max)
    const RealtimeObserved seen = apply_realtime_on_a_thread(priority);
    EXPECT_FALSE(seen.applied) << priority;
    EXPECT_EQ(seen.policy, seen.policy_before) << priority;
    EXPECT_EQ(seen.priority, seen.priority_before) << priority;
  }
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
