#pragma once
// fogbot-server's network side: one authenticated UDP port for every robot and operator. Relays
// operator commands to the robot (rewriting their origin time into the server clock), relays
// telemetry and events back, ingests camera fragments into the detection worker of each robot, and
// runs the IBVS pickup controller of each robot at its own fixed rate.
#include <cstdint>
#include <functional>
#include <map>
#include <future>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "protocol/frame_assembly.hpp"
#include "protocol/transport/endpoint.hpp"
#include "server/ibvs/pickup_controller.hpp"
#include "server/sessions.hpp"
#include "server/view_encoder.hpp"
#include "server/vision/detection_worker.hpp"

namespace fogbot::server {

/// The pickup controller tuned to the simulated robot's grasp spot (docs/sim.md,
/// sim/scene_geometry.hpp): a 0.16 m tag seen from 0.45 m at 600 px focal length is 213.3 px wide.
ibvs::PickupConfig default_pickup();

struct ServerConfig {
  transport::udp::endpoint listen;
  std::uint32_t server_id = 1;
  std::size_t max_sessions = 1024;
  std::int64_t session_timeout_us = 3'000'000;
  std::int64_t ping_period_us = 250'000;
  vision::DetectorConfig detector;
  ibvs::PickupConfig pickup = default_pickup();
  ibvs::CameraModel camera;
  std::uint16_t pickup_ttl_ms = 600;  // the cloud controller's commands expire after this
  bool view = true;
  double view_rate_hz = 5;
  int view_width_px = 160;
  int stop_copies = 3;
  // Detection workers and the view encoder run below the network thread, so that a JPEG decode or
  // an AprilTag search never holds the core a relayed command is waiting for (docs/design.md, Threads).
  vision::ThreadPriority worker_priority = vision::ThreadPriority::idle;
  // The network thread itself: realtime puts it at SCHED_FIFO (apply_net_priority) where permitted.
  vision::NetPriority net_priority = vision::NetPriority::normal;
  /// Called with one record per detection result and per cloud-controller step of an active pickup
  /// (docs/design.md, "Traces"); empty: no trace.
  std::function<void(const nlohmann::json&)> trace;
};

/// Validates a configuration (throws std::invalid_argument naming the bad field).
void validate(const ServerConfig& config);

class ServerNode {
 public:
  ServerNode(transport::asio::io_context& io, const ServerConfig& config, const protocol::Keyring& keys, AccessList acl);
  ~ServerNode();
  void shutdown();
  [[nodiscard]] bool stopped() const { return stopping_; }
  [[nodiscard]] nlohmann::json report() const;
  /// Puts the calling thread at config.net_priority; call it on the thread that runs the io_context,
  /// before it runs. Logs one line with realtime: applied, or refused (no root, CAP_SYS_NICE or
  /// RLIMIT_RTPRIO), which is not an error. Returns whether the thread has the requested priority;
  /// the report's relay.net_priority says "normal", "realtime", "realtime refused" or, if this was
  /// never called, "realtime not applied".
  bool apply_net_priority();
  [[nodiscard]] transport::udp::endpoint local_endpoint() const { return endpoint_->local_endpoint(); }

 private:
  struct Robot {
    explicit Robot(const ServerConfig& config);
    protocol::FrameAssembler assembler;
    std::unique_ptr<vision::DetectionWorker> detector;  // built off the network thread at the first frame
    std::future<std::unique_ptr<vision::DetectionWorker>> detector_coming;
    std::uint64_t frames_before_detector = 0;
    ibvs::PickupController pickup;
    bool pickup_active = false;
    std::int64_t pickup_started_us = 0;
    ibvs::Phase last_phase = ibvs::Phase::idle;
    std::uint64_t pickup_seq = 0;
    std::uint64_t arm_seq = 0;
    bool grasp_sent = false;
    bool grasp_acted = false;  // telemetry shows the arms left idle after the grasp was sent
    // The pickup's last status (done or failed) is repeated at the cloud loop's rate for
    // kFinalStatusRepeatUs after the end, so one lost datagram cannot hide the outcome.
    std::optional<protocol::PickupStatus> final_status;
    std::int64_t final_status_until_us = 0;
    std::int64_t last_view_us = 0;
    protocol::Telemetry telemetry;
    bool have_telemetry = false;
    std::uint64_t frames = 0;
  };

  void on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from);
  void from_operator(Session& op, const protocol::Packet& packet);
  void from_robot(Session& robot, const protocol::Packet& packet);
  void send_to(const Session& peer, const protocol::Message& message);
  void to_operators(std::uint32_t robot_id, const protocol::Message& message);
  Robot& robot_state(std::uint32_t robot_id);
  /// Starts building the robot's detection worker off the network thread, once.
  void prepare_detector(Robot& robot);
  void start_pickup(std::uint32_t robot_id, std::int64_t now_us);
  void end_pickup(std::uint32_t robot_id, Robot& robot, const char* why, protocol::EventCode code);
  void service();      // 5 ms: detection results, views, pings, expiry
  void ibvs_tick();    // the cloud controller's rate
  void schedule(transport::asio::steady_timer& timer, std::int64_t period_us, void (ServerNode::*fn)());

  ServerConfig config_;
  const protocol::Keyring& keys_;
  SessionTable sessions_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  std::map<std::uint32_t, std::unique_ptr<Robot>> robots_;
  std::unique_ptr<ViewEncoder> views_;
  std::shared_ptr<const void> decode_table_;  // vision::hold_decode_table: built once, at start-up
  transport::asio::steady_timer service_timer_, ibvs_timer_;
  std::map<std::uint32_t, transport::udp::endpoint> addresses_;
  std::map<std::uint32_t, std::uint64_t> last_mode_seq_;  // per operator: copies of one mode request
  std::int64_t next_expire_us_ = 0, last_service_us_ = 0;
  // Pings go out a few per service tick, round robin by id, instead of to every session in one
  // burst: 400 sessions signed and sent at once held the network thread for over a millisecond.
  double ping_credit_ = 0;
  std::uint32_t ping_cursor_ = 0;
  std::uint32_t ping_id_ = 0;
  std::optional<bool> net_priority_applied_;  // set by apply_net_priority
  bool stopping_ = false;
  std::int64_t start_us_ = 0;

  struct Counters {
    std::uint64_t relayed_to_robot = 0, relayed_to_operator = 0, unregistered = 0, unsynced_drives = 0,
                  no_robot = 0, not_allowed = 0, frames_completed = 0, detections_sent = 0, views_sent = 0,
                  pickups_started = 0, pickups_done = 0, pickups_failed = 0, pickups_cancelled = 0,
                  sessions_expired = 0, hellos = 0;
  } counters_;
  std::vector<double> detect_ms_, total_ms_, queue_ms_;
  std::vector<double> pickup_times_s_;
  std::vector<double> relay_us_;  // time spent from datagram handling to forward, per relayed command
  std::vector<double> frame_us_;  // network-thread time for a frame's last fragment (copy, hand-over)
  std::vector<double> service_us_;  // network-thread time of one service tick
};

}  // namespace fogbot::server
