#pragma once
// The scheduling class of the server's background threads (detection workers, camera-view encoder).
// The network thread relays commands within microseconds of their arrival only if it gets a core
// the moment a datagram wakes it; on a machine with few cores, a JPEG decode or an AprilTag search
// at the same priority takes that core for milliseconds. Lowering a thread's own priority needs no
// privilege on Linux (raising the network thread's would), so the background threads step down.
#include <cstdint>
#include <optional>
#include <string_view>

namespace fogbot::server::vision {

enum class ThreadPriority : std::uint8_t {
  normal,  // unchanged: competes with the network thread as an equal
  low,     // SCHED_BATCH at nice 19: about 1.5 % of a core against a busy equal, never starved
  idle,    // SCHED_IDLE: runs only on a core that nothing else wants; preempted at once by any
           // normal thread that wakes (the kernel's wakeup check), so it never delays the relay
};

const char* to_string(ThreadPriority priority);
/// "normal", "low" or "idle"; nothing otherwise.
std::optional<ThreadPriority> parse_thread_priority(std::string_view text);

/// Applies `priority` to the calling thread only (Linux scheduling is per thread). Returns false
/// when the kernel refuses (errno says why); the thread then keeps running at its old priority.
bool apply_to_this_thread(ThreadPriority priority);

/// Names the calling thread for top -H, ps -L and /proc (at most 15 characters are kept).
void name_this_thread(const char* name);

}  // namespace fogbot::server::vision
