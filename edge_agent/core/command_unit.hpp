#pragma once
// The edge agent's command unit: receives commands and requests (through the adapter), decides whether
// the robot may move and which arm and mode requests act, and produces the balancer set-point at a
// fixed tick. It composes the per-source liveness (SourceChannel), the priority mux, the ramps, the
// state classification and the request gate (RequestGate), in ros2 diff_drive_controller's order:
// liveness decides first, then the ramps shape.
//
// Pure: time is an argument (int64 microseconds of the edge's monotonic clock), nothing here reads a
// clock, sleeps, allocates after construction or throws after construction.

#include <array>
#include <cstdint>
#include <optional>

#include "edge_agent/core/command_mux.hpp"
#include "edge_agent/core/config.hpp"
#include "edge_agent/core/event_buffer.hpp"
#include "edge_agent/core/height_control.hpp"
#include "edge_agent/core/jerk_limited_ramp.hpp"
#include "edge_agent/core/request_gate.hpp"
#include "edge_agent/core/source_channel.hpp"
#include "edge_agent/core/types.hpp"

namespace fogbot::edge {

class CommandUnit {
 public:
  /// Validates the configuration (throws std::invalid_argument naming the bad field).
  explicit CommandUnit(const EdgeConfig& config);

  /// A drive command that arrived at now_us. Returns what became of it (also counted per source).
  /// An accepted pickup command starts a pickup when none is under way and none was cancelled.
  DriveVerdict on_drive(const DriveCommand& command, int64_t now_us);
  /// Any copy of an explicit stop for a source; the first copy acts, bypassing the window. A teleop
  /// (operator) stop also cancels a running pickup.
  void on_stop(Source source, uint64_t seq, int64_t now_us);
  /// Latches the e-stop: every source off, ramp down at the e-stop deceleration, and no arm action
  /// asked for until a new request after the release. Repeats are harmless.
  void on_estop(int64_t now_us);
  /// Releases a latched e-stop. The robot stays still until a drive command with the deadman bit,
  /// sent after now_us, arrives.
  void on_estop_release(int64_t now_us);
  /// The adapter's view of the server link. Down: every source off, ramp down. Up again: only
  /// commands sent after now_us may move the robot.
  void on_link_state(bool up, int64_t now_us);
  /// The adapter's view of the balancer link (the backend's connected()). The robot's command path
  /// is up while both links are: either one down acts as on_link_state(false), and the path comes
  /// back, fenced at that time, only when both are up again.
  void on_balancer_link_state(bool up, int64_t now_us);
  /// Any copy of an arm request (copies share origin_seq). Returns whether it acted: the first copy
  /// of a request starts one action (TickOutput::arm), never while the e-stop is latched.
  bool on_arm(ArmRequest request, uint64_t origin_seq);
  /// Any copy of a mode message. start_pickup: the first copy of a request calls start_pickup(sent_us,
  /// now_us), later copies do nothing; `sent_us` is the request's send time on the edge clock (now_us
  /// when it cannot be mapped). cancel_pickup and teleop: every copy calls cancel_pickup(now_us).
  void on_mode(ModeRequest mode, uint64_t origin_seq, int64_t sent_us, int64_t now_us);
  /// Operator cancel of the automatic pickup: the pickup source off and cancelled, the pickup no
  /// longer active.
  void cancel_pickup(int64_t now_us);
  /// A new pickup: a cancel no longer holds, pickup commands sent before started_us (the cancelled
  /// pickup's, still in flight) are fenced, so a restart needs no silence of the server's stream but
  /// old commands still cannot move the robot; the pickup becomes active if it was not.
  void start_pickup(int64_t started_us, int64_t now_us);

  /// Advances the unit to now_us; call every tick_us. Does not allocate.
  TickOutput tick(int64_t now_us);

  SourceStatus source_status(Source source) const;
  LivenessState state() const { return state_; }
  bool estop_latched() const { return estop_latched_; }
  bool pickup_cancelled() const { return pickup_cancelled_; }
  const PickupActivity& pickup_activity() const { return pickup_; }
  ArmCommand arm_command() const { return requests_.arm_command(); }
  const EdgeConfig& config() const { return config_; }

 private:
  SourceChannel& channel(Source source) { return channels_[static_cast<std::size_t>(source)]; }
  const SourceChannel& channel(Source source) const {
    return channels_[static_cast<std::size_t>(source)];
  }
  bool asks_for_motion(const DriveCommand& command) const;
  void raise_pickup_cancel(EdgeEvent kind, int64_t now_us);
  void mark_pickup_started(int64_t now_us);
  void update_link(int64_t now_us);

  EdgeConfig config_;
  std::array<SourceChannel, kSourceCount> channels_;
  JerkLimitedRamp linear_;
  JerkLimitedRamp yaw_;
  HeightControl height_;
  EventBuffer events_;
  RequestGate requests_;
  PickupActivity pickup_;
  bool estop_latched_ = false;
  bool link_up_ = true;  // the command path: server_link_up_ && balancer_link_up_
  bool server_link_up_ = true;
  bool balancer_link_up_ = true;
  bool pickup_cancelled_ = false;
  int64_t last_pickup_packet_us_ = 0;
  bool has_ticked_ = false;
  int64_t last_tick_us_ = 0;
  LivenessState state_ = LivenessState::stopped;
};

}  // namespace fogbot::edge
