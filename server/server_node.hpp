#pragma once
// fogbot-server's network side, an adapter around the Relay: one authenticated UDP port for every
// robot and operator, the 5 ms service tick and the cloud controller's tick, the camera ingest and
// the view encoder. It reads the clock once per event, hands the event to the Relay with an Outbox,
// and sends what the Outbox holds. Every rule lives in the Relay and the parts it owns. With a
// cluster configuration it is also a relay node of a fleet: a cluster::FleetLink joins the NATS
// cluster and is told of hellos, telemetry, every Outbox and the ticks (docs/fleet.md).
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include <nlohmann/json.hpp>

#include "protocol/transport/endpoint.hpp"
#include "protocol/transport/fixed_tick.hpp"
#include "server/camera_ingest.hpp"
#include "server/cluster/fleet_link.hpp"
#include "server/cluster/fleet_list.hpp"
#include "server/ingress_policer.hpp"
#include "server/outbox.hpp"
#include "server/relay.hpp"
#include "server/robot_state.hpp"
#include "server/server_config.hpp"
#include "server/server_report.hpp"
#include "server/view_encoder.hpp"

namespace fogbot::server {

class ServerNode {
 public:
  /// Validates the configuration (std::invalid_argument), binds config.listen and starts the ticks
  /// (they run when io runs). `keys` must outlive the node.
  ServerNode(transport::asio::io_context& io, const ServerConfig& config, const protocol::Keyring& keys, AccessList acl);
  ~ServerNode();
  ServerNode(const ServerNode&) = delete;
  ServerNode& operator=(const ServerNode&) = delete;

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
  /// The fleet part (nullptr on a single server).
  [[nodiscard]] const cluster::FleetLink* fleet() const { return fleet_.get(); }

  /// A robot's cloud-side state: its route and pickup session (Relay::export_robot) with its
  /// detection's search state. Call on the thread that runs the io_context.
  [[nodiscard]] RobotCloudState export_robot(std::uint32_t robot_id) const;
  /// Takes a robot over from another server: its sessions (with the addresses they were at), its
  /// pickup session and its search state. False when a session was refused (Relay::adopt_robot) or
  /// an address could not be read. Call on the thread that runs the io_context.
  bool adopt_robot(const RobotCloudState& state);
  /// Resumes a robot's pickup and detection search from a checkpoint another node wrote, its times
  /// delta_us behind this node's clock (Relay::adopt_checkpoint). Call on the io_context's thread.
  bool adopt_checkpoint(const RobotCheckpoint& checkpoint, std::int64_t delta_us);

 private:
  /// The endpoint's gate: the policer's verdict on a datagram before its tag is checked.
  bool police(std::span<const std::uint8_t> datagram, const transport::udp::endpoint& from);
  void on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from);
  void on_hello(std::uint32_t id, const protocol::Hello& hello, const transport::udp::endpoint& from, std::int64_t now_us);
  /// An operator's list request, answered to where it came from (any operator key: the list shows
  /// what its access list lets it drive).
  void on_list_request(std::uint32_t id, const protocol::ListRequest& request, const transport::udp::endpoint& from,
                       std::int64_t now_us);
  void on_service_tick(std::int64_t now_us);  // 5 ms: detection results, views, pings, expiry
  void on_cloud_tick(std::int64_t now_us);    // the cloud controller's rate
  /// Sends the Outbox, logs its lines, forgets the addresses of ended sessions, and clears it.
  void flush();

  ServerConfig config_;
  const protocol::Keyring& keys_;
  Relay relay_;
  IngressPolicer policer_;
  Outbox outbox_;  // reused by every event
  std::unique_ptr<ViewEncoder> views_;
  CameraIngest cameras_;
  std::shared_ptr<const void> decode_table_;  // vision::hold_decode_table: built once, at start-up
  std::unique_ptr<transport::Endpoint> endpoint_;
  // The peers' addresses as sockets need them; the Relay keeps their text (Session::address).
  std::map<std::uint32_t, transport::udp::endpoint> addresses_;
  std::int64_t start_us_ = 0;
  std::optional<bool> net_priority_applied_;  // set by apply_net_priority
  bool stopping_ = false;
  NodeMeasurements measured_;
  cluster::FleetList local_list_;  // a single server's answer to list requests
  std::set<std::uint32_t> known_robots_;
  std::unique_ptr<cluster::FleetLink> fleet_;
  transport::FixedTick service_tick_, cloud_tick_;  // last: they start ticking once everything exists
};

}  // namespace fogbot::server
