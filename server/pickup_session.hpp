#pragma once
// One robot's automatic box pickup as the cloud runs it around the IBVS controller: started and
// ended by operators (start, cancel, restart, e-stop), ended by the robot (its operator drove) or by
// its session expiring; each cloud-loop step turns the controller's command into the pickup
// source's Drive, supervises the grasp from telemetry, and reports the status to the operators, the
// final one (done or failed) repeated for a while so that one lost datagram cannot hide the outcome.
// Pure: time is an argument, and what to send comes back in a PickupOutput.
//
// Copyable plain data (no threads or sockets), so that it can be handed to another server. The only
// pointers are the controller's reason texts (ibvs::PickupStatus::reason and last_failure), which
// point to static strings.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "protocol/messages.hpp"
#include "server/ibvs/pickup_controller.hpp"

namespace fogbot::server {

/// The pickup session's tunables: the controller's, and how its commands go out.
struct PickupSessionConfig {
  ibvs::PickupConfig controller;
  ibvs::CameraModel camera;
  std::uint16_t pickup_ttl_ms = 600;  // the pickup source's Drives expire at the edge after this
  int stop_copies = 3;                // copies of every one-shot command (Stop, grasp, release)
  /// How long the final status is repeated at the loop rate after a pickup is done or failed.
  std::int64_t final_status_repeat_us = 2'000'000;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// What one call decided: messages for the robot, messages for each of its operators, log lines.
struct PickupOutput {
  std::vector<protocol::Message> to_robot;
  std::vector<protocol::Message> to_operators;
  std::vector<std::string> log;
  void clear() {
    to_robot.clear();
    to_operators.clear();
    log.clear();
  }
};

/// How a step ended the pickup, if it did.
enum class PickupEnd : std::uint8_t { none, done, failed };

/// What one cloud-loop step did, for the counters and the trace.
struct PickupStep {
  bool stepped = false;  // false: no pickup was active, the controller did not run
  ibvs::PickupCommand command;
  ibvs::PickupStatus status;
  PickupEnd ended = PickupEnd::none;
  double duration_s = 0;  // start to success, when ended == done
};

/// The outcome a pickup session repeats to its operators after the end, until until_us. status.reason
/// is not read back by PickupSession::restore: it is the text of `reason`.
struct PickupFinalStatus {
  protocol::PickupStatus status;
  ibvs::Reason reason = ibvs::Reason::not_started;
  std::int64_t until_us = 0;
};

/// A pickup session's dynamic state, without its configuration: what another server needs to continue
/// the pickup where it was (docs/fleet.md, "The pickup checkpoint"; server/robot_checkpoint.hpp
/// encodes it).
struct PickupCheckpoint {
  ibvs::PickupController::State controller;
  bool active = false;
  std::int64_t started_us = 0;
  ibvs::Phase last_phase = ibvs::Phase::idle;
  std::uint64_t pickup_id = 0;  // the start request's origin_seq, in every status of this pickup
  std::uint64_t pickup_seq = 0;
  std::uint64_t arm_seq = 0;  // below 2^32: an Arm id is the robot's id in the high half, this in the low
  bool grasp_sent = false;
  bool grasp_acted = false;
  std::optional<PickupFinalStatus> final_status;
};

/// Moves every absolute time of the checkpoint by delta_us (it was taken on another node's clock):
/// started_us, the final status's until_us and the controller's (ibvs::shift_times).
void shift_times(PickupCheckpoint& checkpoint, std::int64_t delta_us);

/// One robot's pickup: see the top of this file.
class PickupSession {
 public:
  /// Validates the configuration (std::invalid_argument).
  PickupSession(std::uint32_t robot_id, const PickupSessionConfig& config);

  /// An operator's start request (a new one: copies are filtered by the relay), `pickup_id` its
  /// origin_seq, `tag_id` its Mode's tag (-1: none named; ibvs::PickupController::start says which
  /// tag is then followed). Starts, or restarts from any phase; the outcome of an earlier run is no
  /// longer repeated. Every status of this pickup carries pickup_id, so that an operator tells it
  /// from a status of the one before that was still in flight.
  void start(std::int64_t now_us, std::uint64_t pickup_id, int tag_id, PickupOutput& out);
  /// Ends an active pickup: the controller stops, the robot gets stop_copies explicit Stops of the
  /// pickup source and a cancel Mode (rather than waiting for the source's window to expire), the
  /// operators an Event `code` "pickup ended: why". Unless the step had an outcome already, they also
  /// get this pickup's final status, repeated like an outcome: failed when `code` is pickup_failed,
  /// else idle, its reason `why`. False (nothing done) when none was active.
  bool end(std::int64_t now_us, const std::string& why, protocol::EventCode code, PickupOutput& out);
  /// The robot reports that its operator drove (EventCode::pickup_cancelled_by_operator): the edge
  /// has already dropped the pickup source, so only the controller stops. False when none was active.
  bool on_operator_drove(std::int64_t now_us, PickupOutput& out);
  /// The robot's session expired: the controller stops, nothing can be sent to the robot.
  bool on_robot_gone(std::int64_t now_us);

  /// Robot telemetry. robot_time_on_server_us: its time on the server's clock when the robot's clock
  /// is synced (the controller's odometry needs it), else nothing. While a grasp is requested, the
  /// arm phase supervises it: leaving idle confirms the request arrived, hands on the box end the
  /// "box moved" check, holding with the box grasped is success, failed is failure.
  void on_telemetry(const protocol::Telemetry& telemetry, std::optional<std::int64_t> robot_time_on_server_us,
                    std::int64_t now_us);
  /// A detection of the target (capture time on the server's clock); ignored unless active.
  void on_features(const ibvs::Features& features);
  /// The robot's measured round trip.
  void on_round_trip(std::int64_t rtt_us);

  /// A new configuration for this robot (its own camera: config_for_camera). Applied now when no
  /// pickup is active, else at the next start, so that a running pickup never changes its geometry
  /// mid-way. Validates (std::invalid_argument); the request and command sequences carry on.
  void reconfigure(const PickupSessionConfig& config);
  /// The robot's own configuration arrived while a pickup runs that was started without it (on the
  /// server's defaults: no box tag, so the largest tag in view, and a camera that may not be the
  /// robot's). Before a grasp has been asked for, the pickup starts over under it: from its own start
  /// time (so its time-outs still count from there), with the tag its operator named, the same
  /// pickup id; true when it did. After that, or with no pickup active, reconfigure().
  bool restart_with(const PickupSessionConfig& config);

  /// One cloud-loop step. Active: the controller's command as a pickup-source Drive; a grasp request
  /// as stop_copies Arm copies, then repeated each step with the same id until telemetry shows the
  /// arms moving (the edge acts once per id); a release on abort; the status to the operators; at
  /// success, stop_copies Stops and a "box grasped" event; at failure, end(). Not active: the final
  /// status again, for final_status_repeat_us after the end. round_trip_us is shown in the status.
  PickupStep step(std::int64_t now_us, std::int64_t round_trip_us, PickupOutput& out);

  [[nodiscard]] bool active() const { return active_; }
  [[nodiscard]] std::uint32_t robot_id() const { return robot_id_; }
  /// The tag the controller follows (-1: none locked yet).
  [[nodiscard]] int target_tag_id() const { return controller_.status().tag_id; }
  [[nodiscard]] const ibvs::PickupController& controller() const { return controller_; }
  [[nodiscard]] const PickupSessionConfig& config() const { return config_; }

  /// The session's dynamic state (the configuration and the robot's id apart).
  [[nodiscard]] PickupCheckpoint checkpoint() const;
  /// Continues from a checkpoint of a session of the same robot under this session's configuration:
  /// given the same inputs, it sends what the session the checkpoint came from would have sent.
  void restore(const PickupCheckpoint& checkpoint);

 private:
  void send_arm(protocol::ArmActionKind action, int copies, PickupOutput& out) const;
  void send_stops(std::int64_t now_us, PickupOutput& out);

  std::uint32_t robot_id_;
  PickupSessionConfig config_;
  ibvs::PickupController controller_;
  bool active_ = false;
  std::int64_t started_us_ = 0;
  int requested_tag_id_ = -1;  // the start's tag (-1: none named), for restart_with
  ibvs::Phase last_phase_ = ibvs::Phase::idle;  // for the log line at each phase change
  std::uint64_t pickup_id_ = 0;                 // the start request's origin_seq (protocol::PickupStatus)
  std::uint64_t pickup_seq_ = 0;                // origin_seq of the pickup source's Drives and Stops
  std::uint64_t arm_seq_ = 0;                   // one per grasp or release request
  bool grasp_sent_ = false;
  bool grasp_acted_ = false;  // telemetry shows the arms left idle after the grasp was sent
  std::optional<PickupSessionConfig> next_config_;  // for the next start (reconfigure while active)
  std::optional<protocol::PickupStatus> final_status_;
  ibvs::Reason final_reason_ = ibvs::Reason::not_started;  // the code of final_status_'s reason text
  std::int64_t final_status_until_us_ = 0;
};

}  // namespace fogbot::server
