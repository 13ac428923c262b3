#pragma once
// Value types shared by the edge agent's command core: command sources, liveness states, the commands
// and requests the adapter hands in, and what one 200 Hz tick hands out. Plain data, no behaviour
// beyond names.

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

namespace fogbot::edge {

/// A command source, listed lowest-numbered first; priority is decided by the mux, not by the number.
enum class Source : uint8_t { teleop = 0, pickup = 1 };
inline constexpr std::size_t kSourceCount = 2;

/// "teleop" or "pickup".
const char* to_string(Source source);

/// How a source's liveness window is chosen: the paper's fixed sliding window, or one adapted to the
/// source's measured packet cadence and delay spread (the default).
enum class LivenessMode : uint8_t { fixed, adaptive };

/// "fixed" or "adaptive".
const char* to_string(LivenessMode mode);

/// What the command unit is doing, reported in telemetry.
enum class LivenessState : uint8_t {
  stopped,       ///< no live source and the set-point is at rest
  active,        ///< a live source delivered a fresh command since the previous tick
  holding,       ///< a live source is within its window, but no fresh command arrived this tick
  ramping_down,  ///< no live source; the set-point is still ramping towards rest
  estopped,      ///< the e-stop is latched (ramping at the e-stop deceleration or at rest)
  link_lost,     ///< the adapter reported the server link down
};

/// "stopped", "active", "holding", "ramping_down", "estopped", "link_lost".
const char* to_string(LivenessState state);

/// One drive command as decoded by the adapter.
///
/// `seq` is the sender's per-source sequence number; the sender increments it once per command packet
/// (drive or stop), and the redundant copies of one stop share one seq. `sent_us` is the sender's send
/// time already mapped onto the edge's monotonic clock. A command older than `ttl_ms` is dropped.
struct DriveCommand {
  Source source = Source::teleop;
  uint64_t seq = 0;
  int64_t sent_us = 0;
  float linear_mps = 0.0F;
  float yaw_rate_radps = 0.0F;
  float height_rate_mps = 0.0F;  ///< knee motion expressed as body height rate
  bool deadman = false;          ///< no motion of any kind without it
  uint16_t ttl_ms = 0;           ///< 0 is invalid (the command would already be stale)
  /// Optional absolute height target; when set it replaces height_rate_mps (clamped to the limits).
  std::optional<float> height_target_m;
};

/// An arm action asked for by the operator or the pickup controller (none: no action).
enum class ArmRequest : uint8_t { none, grasp, release, clap, disco };

/// "none", "grasp", "release", "clap", "disco".
const char* to_string(ArmRequest request);

/// The arm request handed to the balancer every tick: each new `seq` starts `request` once, and a
/// repeated seq starts nothing.
struct ArmCommand {
  ArmRequest request = ArmRequest::none;
  uint32_t seq = 0;
};

/// What a mode message asks for.
enum class ModeRequest : uint8_t { teleop, start_pickup, cancel_pickup };

/// The automatic pickup as the edge knows it: whether one is under way, and when pickups began.
/// A pickup starts with the first copy of a start request, or with the first accepted pickup command
/// while none is under way and none was cancelled (every copy of the request may have been lost);
/// it ends with a cancel (mode message) or when the operator takes over.
struct PickupActivity {
  bool active = false;
  uint64_t starts = 0;                    ///< times a pickup became active
  std::optional<int64_t> first_start_us;  ///< edge clock; none before the first start
};

/// The set-point handed to the balancer every tick. There is deliberately no "disable" field: no path
/// of the command core can switch balancing off.
struct Setpoint {
  float linear_mps = 0.0F;
  float yaw_rate_radps = 0.0F;
  float height_m = 0.0F;
};

/// Per-source liveness telemetry.
struct SourceStatus {
  int64_t window_us = 0;  ///< the window after a packet of mean delay (fixed: the fixed window)
  uint64_t received = 0;  ///< every drive packet handed in
  uint64_t lost = 0;      ///< sequence gaps not (yet) filled by late packets
  uint64_t reordered = 0; ///< older than the newest seen; never applied
  uint64_t duplicated = 0;///< a seq seen before
  uint64_t stale = 0;     ///< older than its TTL
  uint64_t fenced = 0;    ///< in sequence and within TTL, but sent before a stop, e-stop release or
                          ///< link return (or arrived while e-stopped or with the link down)
  uint64_t invalid = 0;   ///< non-finite values, zero TTL, or sent too far in the future
  int64_t period_us = 0;  ///< estimated sender period (0 until measured)
  int64_t spread_us = 0;  ///< modelled standard deviation of an arrival (delay and cadence)
  bool on = false;        ///< the source's liveness switch
};

/// Things worth a log line at the console and the server.
enum class EdgeEvent : uint8_t {
  none,
  source_on,                     ///< a source's switch turned on (its first live packet)
  window_expired,                ///< a source's switch turned off: no packet within its window
  deadman_released,              ///< a source sent a command without the deadman bit
  stop_received,                 ///< the first copy of an explicit stop acted
  estop_latched,
  estop_released,
  link_lost,
  link_restored,
  stale_dropped,                 ///< commands older than their TTL were dropped (coalesced)
  pickup_cancelled_by_operator,  ///< operator drive input, or an operator stop, ended the pickup
  pickup_cancelled,              ///< cancel_pickup() (operator mode message)
  pickup_started,                ///< a pickup became active (PickupActivity)
};

/// The enumerator's name: "none", "source_on", ..., "pickup_started".
const char* to_string(EdgeEvent event);

/// One event with the edge time it was raised at and the source it concerns, if any.
struct EventRecord {
  EdgeEvent kind = EdgeEvent::none;
  std::optional<Source> source;
  int64_t at_us = 0;
};

inline constexpr std::size_t kMaxEventsPerTick = 16;

/// What one tick hands to the balancer and to telemetry.
struct TickOutput {
  Setpoint setpoint;
  LivenessState state = LivenessState::stopped;
  std::optional<Source> active_source;  ///< whose command is shaping the set-point (grasp passthrough)
  ArmCommand arm;                       ///< the latest arm request that acted
  bool pickup_active = false;           ///< PickupActivity::active after this tick
  std::array<EventRecord, kMaxEventsPerTick> events{};  ///< raised since the previous tick
  std::size_t event_count = 0;
  uint64_t events_dropped = 0;  ///< events that did not fit since the previous tick
};

}  // namespace fogbot::edge
