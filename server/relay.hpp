#pragma once
// The relay's rules, for every robot and operator: who may register (the SessionTable and its
// access list), where each verified datagram goes (an operator's to its bound robot, a robot's to
// its operators), what is rewritten on the way (origin times into the server's clock, the command
// source to teleop), what is refused (drives whose age cannot be judged), and how operators' mode
// requests and e-stops start and end each robot's PickupSession. It also runs the pickup sessions'
// cloud-loop steps, the pings and the expiry of silent sessions.
//
// In cluster mode (RelayConfig::cluster, docs/fleet.md) the same rules serve a fleet of relay
// nodes: an operator's command for a robot attached to another node goes to the Outbox's cluster
// list (down) instead of being dropped, a command from another node's operator is judged here as a
// local operator's is (on_remote_command, with the node-to-node clock), and a robot watched from
// other nodes also has its traffic for operators put on the cluster list (up). Without it nothing of
// this happens.
//
// Pure: no sockets and no clock. The adapter passes each event's time and an Outbox, and sends what
// the Outbox holds. Per-datagram work allocates nothing once the Outbox has grown.
#include <set>
#include <utility>
#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "common/camera_model.hpp"
#include "protocol/keys.hpp"
#include "protocol/messages.hpp"
#include "server/outbox.hpp"
#include "server/pickup_session.hpp"
#include "server/ping_schedule.hpp"
#include "server/report_samples.hpp"
#include "server/robot_checkpoint.hpp"
#include "server/robot_state.hpp"
#include "server/sessions.hpp"
#include "server/vision/detection_types.hpp"

namespace fogbot::server {

/// The relay's tunables, validated by the Relay at construction.
struct RelayConfig {
  std::size_t max_sessions = 1024;
  std::int64_t session_timeout_us = 3'000'000;
  std::int64_t ping_period_us = 250'000;
  PickupSessionConfig pickup;  // its stop_copies is also how many copies of a start request go out
  /// A relay node of a fleet (docs/fleet.md): see the top of this file.
  bool cluster = false;
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// What the relay did, counted for the report.
struct RelayCounters {
  std::uint64_t hellos = 0, not_allowed = 0;  // refused hellos (any reason)
  /// Refused hellos by reason (index: protocol::HelloResult; accepted's stays 0).
  std::array<std::uint64_t, 4> refused_by_result{};
  std::uint64_t unregistered = 0;             // verified datagrams from peers without a session
  std::uint64_t relayed_to_robot = 0, relayed_to_operator = 0;
  std::uint64_t unsynced_drives = 0;          // operator drives dropped: the operator's clock is not synced
  std::uint64_t no_robot = 0;                 // operator commands for a robot without a session
  std::uint64_t detections_sent = 0;
  std::uint64_t pickups_started = 0, pickups_done = 0, pickups_failed = 0, pickups_cancelled = 0;
  std::uint64_t sessions_expired = 0;
  std::uint64_t camera_infos = 0;           // robots' CameraInfo taken (and acknowledged)
  std::uint64_t camera_infos_refused = 0;   // ... refused: the pickup configuration would not validate
  // Cluster mode only.
  std::uint64_t to_cluster_down = 0;   // operator commands for a robot attached to another node
  std::uint64_t to_cluster_up = 0;     // a robot's messages for its operators on other nodes
  std::uint64_t remote_commands = 0;   // commands of other nodes' operators judged here
  std::uint64_t robots_released = 0;   // robots whose session ended here because they attached elsewhere
};

/// What became of a verified datagram that is not a hello.
enum class Delivery : std::uint8_t {
  unregistered,     // its sender has no session (counted; ignored, so that it says hello again)
  handled,          // relayed, answered or absorbed; the Outbox holds what to send
  camera_fragment,  // a robot's camera fragment: for the adapter's frame assembly and detection
};

/// What a detection result did, for the trace.
struct DetectionUse {
  ibvs::Features features;     // the controller's input (capture time on the server's clock)
  bool pickup_active = false;  // the robot's pickup is running
};

/// One robot's cloud-loop step, for the trace.
struct StepRecord {
  std::uint32_t robot_id = 0;
  PickupStep step;
  std::int64_t clock_offset_us = 0;  // the robot's clock minus the server's
  std::int64_t min_rtt_us = 0;
};

/// The server's rules for every robot and operator: see the top of this file.
class Relay {
 public:
  /// Validates the configuration (std::invalid_argument). `keys` must outlive the relay.
  Relay(const RelayConfig& config, const protocol::Keyring& keys, AccessList acl);

  /// A verified hello from `id`, which came from `from`: opens or refreshes its session and answers
  /// with a HelloAck (accepted, or why not).
  void on_hello(std::uint32_t id, const protocol::Hello& hello, const PeerAddress& from, std::int64_t now_us, Outbox& out);

  /// Any other verified datagram. moved_to: the sender's address when it differs from the one the
  /// adapter knew (nullptr: the same; formatting it per datagram would cost the relay path).
  Delivery on_datagram(const protocol::Packet& packet, const PeerAddress* moved_to, std::int64_t now_us, Outbox& out);

  /// A detection of one of robot_id's frames: the target tag to its pickup session (when the robot's
  /// clock is synced), the detections to its operators.
  DetectionUse on_detection(std::uint32_t robot_id, const vision::DetectionResult& result, std::int64_t now_us,
                            Outbox& out);

  /// The cloud controller's tick: one step of every pickup session (see PickupSession::step).
  /// Returns the steps of active pickups, valid until the next call.
  const std::vector<StepRecord>& on_cloud_tick(std::int64_t now_us, Outbox& out);

  /// The 5 ms service tick: the pings due (PingSchedule), and every 100 ms the expiry of silent
  /// sessions. An expired robot's pickup ends and its operators are told; an expired operator's
  /// robot gets a teleop Stop at once (it would stop by itself when teleop goes quiet).
  void on_service_tick(std::int64_t now_us, Outbox& out);

  /// Sends message to every operator bound to robot_id (counted as relayed): the camera view path.
  /// A robot watched from other nodes (set_remote_operators) also has it put on the cluster list.
  void to_operators(std::uint32_t robot_id, const protocol::Message& message, Outbox& out);
  [[nodiscard]] bool has_operators(std::uint32_t robot_id) const {
    return sessions_.has_operators(robot_id) || remote_watched_.contains(robot_id);
  }

  /// Cluster mode: a command of operator_id, an operator of another node, for robot_id attached
  /// here. It is judged as a local operator's command (source, pickup requests, e-stop), its origin
  /// time mapped from the operator's node's clock with origin_clock (that node's ClockSync here); a
  /// drive is dropped (unsynced_drives) while origin_clock has no offset.
  void on_remote_command(std::uint32_t operator_id, std::uint32_t robot_id, const protocol::Message& message,
                         const protocol::ClockSync& origin_clock, std::int64_t now_us, Outbox& out);
  /// Cluster mode: operator_id, a remote operator of robot_id, went silent: if it drove (a drive or
  /// stop of its reached the robot), the robot gets a teleop Stop at once, as for a local operator
  /// whose session expired; one that only watched stops nothing.
  void on_remote_operator_gone(std::uint32_t operator_id, std::uint32_t robot_id, std::int64_t now_us, Outbox& out);
  /// Cluster mode: whether operators on other nodes watch robot_id (its traffic goes up as well).
  void set_remote_operators(std::uint32_t robot_id, bool watched);
  /// Cluster mode: robot_id is attached to another node now. Its session and its pickup end here at
  /// once and silently (nothing is sent to the robot, which obeys the other node); its operators
  /// here stay, their commands go to the cluster. False when it had no session here.
  bool release_robot(std::uint32_t robot_id, std::int64_t now_us, Outbox& out);
  [[nodiscard]] bool pickup_active(std::uint32_t robot_id) const;

  /// The robot's route and pickup session as one value (roi left empty: the detection worker has it).
  [[nodiscard]] RobotCloudState export_robot(std::uint32_t robot_id) const;
  /// Continues a robot handed over from another relay: its sessions, its operators' mode sequence and
  /// its pickup session replace what this relay had for them. False when a session was refused
  /// (SessionTable::adopt); the rest is adopted all the same.
  bool adopt_robot(const RobotCloudState& state);
  /// Resumes a robot's pickup from a checkpoint another node wrote (its times delta_us behind this
  /// node's clock): the pickup session, configured for the robot's camera when this relay has its
  /// CameraInfo (the server's defaults otherwise), replaces the one this relay had for the robot;
  /// the route is this relay's own (roi is the detection worker's: ServerNode::adopt_checkpoint).
  /// A pickup resumed before the robot's CameraInfo arrived takes the camera when it does, at once
  /// and from where it is (a pickup started here keeps its geometry to its end). False, and nothing
  /// changed, when the shift is out of range.
  bool adopt_checkpoint(const RobotCheckpoint& checkpoint, std::int64_t delta_us);

  /// The camera and pickup geometry robot_id sent (CameraInfo), or nullptr: the server's defaults.
  [[nodiscard]] const camera::RobotCamera* robot_camera(std::uint32_t robot_id) const;
  /// One line per robot that sent its camera (camera::describe), for the report.
  [[nodiscard]] std::map<std::string, std::string> robot_camera_lines() const;

  [[nodiscard]] const RelayCounters& counters() const { return counters_; }
  [[nodiscard]] const ReportSamples& pickup_times_s() const { return pickup_times_s_; }
  [[nodiscard]] const SessionTable& sessions() const { return sessions_; }
  [[nodiscard]] const RelayConfig& config() const { return config_; }

 private:
  /// The operator a command comes from: a local session, or another node's operator (remote).
  struct OperatorView {
    std::uint32_t id = 0;
    std::uint32_t robot_id = 0;  // the robot it is bound to
    const protocol::ClockSync& clock;  // maps its origin times into this relay's clock
    bool remote = false;
    Session* session = nullptr;  // a local operator's session here (nullptr: remote)
  };
  void from_operator(const OperatorView& op, const protocol::Message& message, std::int64_t now_us, Outbox& out);
  void send_to_cluster(const OperatorView& op, protocol::Message message, Outbox& out);
  void from_robot(Session& robot, const protocol::Message& message, std::int64_t now_us, Outbox& out);
  void expire(std::int64_t now_us, Outbox& out);
  /// A robot's camera: stored, its pickup session reconfigured, acknowledged.
  void on_camera_info(const Session& robot, const protocol::CameraInfo& info, Outbox& out);
  PickupSession& pickup_of(std::uint32_t robot_id);
  /// Sends what a pickup session decided (to_robot only while the robot has a session) and clears it.
  void deliver(std::uint32_t robot_id, Outbox& out);

  RelayConfig config_;
  SessionTable sessions_;
  PingSchedule pings_;
  std::map<std::uint32_t, PickupSession> pickups_;
  std::map<std::uint32_t, camera::RobotCamera> cameras_;  // the robots that sent a CameraInfo
  std::set<std::uint32_t> resumed_without_camera_;          // pickups adopted before their CameraInfo
  std::map<std::uint32_t, std::uint64_t> last_mode_seq_;  // per operator: copies of one mode request
  std::set<std::uint32_t> remote_watched_;                  // cluster mode: robots with remote operators
  // Cluster mode: (robot, operator) of the remote operators whose drive or stop reached a robot here.
  static constexpr std::size_t kMaxRemoteDrivers = 4096;
  std::set<std::pair<std::uint32_t, std::uint32_t>> remote_drivers_;
  PickupOutput pickup_out_;                                // reused
  std::vector<StepRecord> steps_;                          // reused
  std::int64_t next_expire_us_ = 0;
  RelayCounters counters_;
  ReportSamples pickup_times_s_;
};

}  // namespace fogbot::server
