#include "server/vision/thread_priority.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cstring>
#include <string>

namespace fogbot::server::vision {

const char* to_string(ThreadPriority priority) {
  switch (priority) {
    case ThreadPriority::normal: return "normal";
    case ThreadPriority::low: return "low";
    case ThreadPriority::idle: return "idle";
  }
  return "unknown";
}

std::optional<ThreadPriority> parse_thread_priority(std::string_view text) {
  for (const auto p : {ThreadPriority::normal, ThreadPriority::low, ThreadPriority::idle}) {
    if (text == to_string(p)) return p;
  }
  return std::nullopt;
}

bool apply_to_this_thread(ThreadPriority priority) {
  if (priority == ThreadPriority::normal) return true;
  // sched_setscheduler(0) and setpriority(PRIO_PROCESS, tid) act on one thread on Linux, not on the
  // process (sched(7), setpriority(2) BUGS).
  const sched_param param{0};
  const int policy = priority == ThreadPriority::idle ? SCHED_IDLE : SCHED_BATCH;
  if (sched_setscheduler(0, policy, &param) != 0) return false;
  // SCHED_IDLE ignores nice; under SCHED_BATCH nice 19 gives the smallest weight (15 against 1024).
  if (priority == ThreadPriority::low && setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), 19) != 0) return false;
  return true;
}

const char* to_string(NetPriority priority) {
  switch (priority) {
    case NetPriority::normal: return "normal";
    case NetPriority::realtime: return "realtime";
  }
  return "unknown";
}

std::optional<NetPriority> parse_net_priority(std::string_view text) {
  for (const auto p : {NetPriority::normal, NetPriority::realtime}) {
    if (text == to_string(p)) return p;
  }
  return std::nullopt;
}

bool apply_realtime_to_this_thread(int priority) {
  // One call: the kernel either switches the thread or changes nothing. SCHED_RESET_ON_FORK keeps the
  // class from spreading: the network thread starts fogbot-det-init threads (std::async), and a worker
  // at --worker-priority normal keeps whatever class it inherited.
  const sched_param param{priority};
  return sched_setscheduler(0, SCHED_FIFO | SCHED_RESET_ON_FORK, &param) == 0;
}

void name_this_thread(const char* name) {
  char truncated[16] = {};
  std::strncpy(truncated, name, sizeof truncated - 1);
  pthread_setname_np(pthread_self(), truncated);
}

}  // namespace fogbot::server::vision
