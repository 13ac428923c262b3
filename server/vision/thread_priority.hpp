#pragma once
// The scheduling class of the server's background threads (detection workers, camera-view encoder).
// The network thread relays commands within microseconds of their arrival only if it gets a core
// the moment a datagram wakes it; on a machine with few cores, a JPEG decode or an AprilTag search
// at the same priority takes that core for milliseconds. Lowering a thread's own priority needs no
// privilege on Linux (raising the network thread's would), so the background threads step down.
// Where the privilege exists, the network thread can also step up (NetPriority::realtime).
#include <cstdint>
#include <optional>
#include <string_view>

namespace fogbot::server::vision {

enum class ThreadPriority : std::uint8_t {
  normal,  // unchanged: competes with the network thread as an equal
  low,     // SCHED_BATCH at nice 19: about 1.5 % of a core against a busy equal, never starved
  idle,    // SCHED_IDLE: runs only on a core that nothing else wants; preempted by a normal
           // thread that wakes there, though on 6.18 (EEVDF) not always at once: the relay then
           // waits up to a scheduler tick (README, "Relay"; NetPriority::realtime does not)
};

const char* to_string(ThreadPriority priority);
/// "normal", "low" or "idle"; nothing otherwise.
std::optional<ThreadPriority> parse_thread_priority(std::string_view text);

/// Applies `priority` to the calling thread only (Linux scheduling is per thread). Returns false
/// when the kernel refuses (errno says why); the thread then keeps running at its old priority.
bool apply_to_this_thread(ThreadPriority priority);

/// The network thread's scheduling class. A type of its own, apart from ThreadPriority, so that no
/// background thread can be given a real-time class: a busy detection worker at SCHED_FIFO would
/// hold its core against every normal thread on the machine.
enum class NetPriority : std::uint8_t {
  normal,    // unchanged
  realtime,  // SCHED_FIFO at kNetRealtimePriority: preempts every normal thread the moment it wakes
};

const char* to_string(NetPriority priority);
/// "normal" or "realtime"; nothing otherwise.
std::optional<NetPriority> parse_net_priority(std::string_view text);

/// The SCHED_FIFO priority of the network thread: modest on the 1..99 scale, below the kernel's own
/// real-time threads (threaded interrupt handlers run at 50, migration and watchdog at 99).
inline constexpr int kNetRealtimePriority = 10;

/// Puts the calling thread (only) at SCHED_FIFO with `priority` (1..99). Needs root, CAP_SYS_NICE or
/// an RLIMIT_RTPRIO of at least `priority`; returns false when the kernel refuses (errno says why),
/// and the thread then keeps its old class and priority. Threads the caller starts afterwards begin
/// at SCHED_OTHER (SCHED_RESET_ON_FORK) rather than inheriting the real-time class.
bool apply_realtime_to_this_thread(int priority);

/// Names the calling thread for top -H, ps -L and /proc (at most 15 characters are kept).
void name_this_thread(const char* name);

}  // namespace fogbot::server::vision
