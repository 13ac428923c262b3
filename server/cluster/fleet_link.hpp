#pragma once
// A relay node's part of the fleet (docs/fleet.md), composed around the ServerNode's Relay: the
// NATS link, the attach registry, the remote routes, the node clocks, the fleet list and the
// checkpoint policy. It runs on the network thread and makes no NATS call there: it hands the
// NatsLink what to publish, subscribe and store, and takes what the link posts back.
//
// ServerNode calls it at six points: a robot's hello (admit_robot_hello, on_robot_attached), a
// robot's telemetry (on_robot_telemetry), every Outbox it sends (publish, on_forgotten), its two
// ticks, and a list request. Every decision is the pure parts'; this class only routes between them.
#include <boost/asio.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <set>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "protocol/cluster_envelope.hpp"
#include "protocol/receiver.hpp"
#include "server/cluster/attach_registry.hpp"
#include "server/cluster/checkpoint_policy.hpp"
#include "server/cluster/cluster_config.hpp"
#include "server/cluster/fleet_list.hpp"
#include "server/cluster/fleet_measurements.hpp"
#include "server/cluster/nats_link.hpp"
#include "server/cluster/node_clocks.hpp"
#include "server/cluster/remote_routes.hpp"
#include "server/outbox.hpp"
#include "server/relay.hpp"
#include "server/robot_checkpoint.hpp"

namespace fogbot::server::cluster {

/// What the fleet needs of the node it serves.
struct FleetHost {
  Relay& relay;
  Outbox& outbox;
  /// Sends what the Outbox holds (ServerNode::flush).
  std::function<void()> flush;
  /// The robot's whole cloud state (ServerNode::export_robot: what a checkpoint is made of), and
  /// resuming a pickup from a checkpoint whose times are delta_us behind this node's clock
  /// (ServerNode::adopt_checkpoint).
  std::function<RobotCloudState(std::uint32_t robot_id)> export_robot;
  std::function<bool(const RobotCheckpoint& checkpoint, std::int64_t delta_us)> adopt_checkpoint;
  /// The monotonic clock (transport::now_us) for the events that come from NATS, and the wall clock
  /// (checkpoint ages).
  std::function<std::int64_t()> now_us;
  std::function<std::int64_t()> wall_now_us;
  /// A detection worker's reply to this node (docs/fleet.md, "Detection workers"), bytes valid
  /// during the call; empty: the node offloads no detection and does not subscribe to replies.
  std::function<void(std::span<const std::uint8_t> bytes)> on_detect_reply = {};
};

class FleetLink {
 public:
  /// Validates the configuration (std::invalid_argument), needs this node's own key (role
  /// `server`, id node_id) in `keys`, and starts the NATS link. `keys` must outlive the link.
  /// Pickups are checkpointed with the pickup checkpoint's codec (server/robot_checkpoint.hpp).
  FleetLink(boost::asio::io_context& io, std::uint32_t node_id, const ClusterConfig& config,
            const protocol::Keyring& keys, FleetHost host);
  ~FleetLink();
  FleetLink(const FleetLink&) = delete;
  FleetLink& operator=(const FleetLink&) = delete;

  /// Ends the NATS link (bounded: see NatsLink::stop). Nothing is published afterwards.
  void shutdown();

  /// Queues a signed detection job (detect::encode_job) for the workers' queue group. False when
  /// the publish queue was full (the oldest waiting message made room).
  bool publish_detect_job(std::vector<std::uint8_t> bytes);

  /// Whether a robot's hello may be accepted (AttachRegistry::admits).
  bool admit_robot_hello(std::uint32_t robot_id, const protocol::Hello& hello);
  /// A robot's hello was accepted: record the attachment, listen on its `down` subject, read its
  /// checkpoint.
  void on_robot_attached(std::uint32_t robot_id, const protocol::Hello& hello, std::int64_t now_us);
  /// A robot's telemetry: resumes its checkpointed pickup when the policy says so.
  void on_robot_telemetry(std::uint32_t robot_id, const protocol::Telemetry& telemetry, std::int64_t now_us);
  /// Publishes the Outbox's cluster messages (before the Outbox is cleared).
  void publish(const std::vector<ClusterOutgoing>& messages, std::int64_t now_us);
  /// A peer whose session ended here (Outbox::forgotten).
  void on_forgotten(std::uint32_t peer_id);
  void on_service_tick(std::int64_t now_us);
  void on_cloud_tick(std::int64_t now_us);
  /// The answer to an operator's list request: the fleet's robots that its access list lets it see.
  [[nodiscard]] protocol::RobotList list(const protocol::ListRequest& request, std::uint32_t operator_id,
                                         std::int64_t now_us) const;

  /// The report's "cluster" section.
  [[nodiscard]] nlohmann::json report() const;
  [[nodiscard]] const AttachRegistry& registry() const { return registry_; }
  [[nodiscard]] const NodeClocks& clocks() const { return clocks_; }
  [[nodiscard]] NatsLinkStats link_stats() const { return link_->stats(); }

 private:
  void on_message(const Subscription& on, std::span<const std::uint8_t> bytes);
  void on_kv(KvResult result);
  void on_watch(const KvEntry& entry);
  void on_down(const protocol::Envelope& envelope, std::int64_t now_us);
  void on_up(const protocol::Envelope& envelope);
  void on_attach_result(const KvResult& result, std::int64_t now_us);
  void on_checkpoint_read(const KvResult& result, std::int64_t now_us);
  /// Acts on what the registry and the routes decided: superseded robots released, relay_moved
  /// told, due writes started, watch changes given to the Relay, subscriptions brought up to date.
  void pump(std::int64_t now_us);
  /// Tells the Relay which robots are watched from other nodes now.
  void apply_watch_changes();
  void sync_subscriptions();
  /// Signs and publishes one envelope.
  void send(SubjectKind kind, const std::string& subject, std::uint32_t robot_id, std::uint32_t peer_id,
            const protocol::Message& message, std::int64_t now_us);
  [[nodiscard]] bool robot_here(std::uint32_t robot_id) const;
  [[nodiscard]] std::vector<std::uint8_t> signed_value(RecordKind kind, std::uint32_t robot_id, std::uint64_t epoch,
                                                      std::int64_t now_us, std::vector<std::uint8_t> payload) const;

  const std::uint32_t node_id_;
  const ClusterConfig config_;
  const protocol::Keyring& keys_;
  const protocol::Key& own_key_;
  FleetHost host_;
  std::set<std::uint32_t> known_robots_;  // robot ids of the key directory

  AttachRegistry registry_;
  RemoteRoutes routes_;
  NodeClocks clocks_;
  FleetList fleet_list_;
  CheckpointPolicy checkpoints_;
  protocol::EnvelopeReceiver receiver_;
  protocol::Sequencer sequencer_;
  std::vector<std::uint8_t> envelope_buffer_;
  std::map<std::uint64_t, AttachWrite> writes_in_flight_;  // by KvRequest::tag
  std::uint64_t next_tag_ = 1;
  std::map<std::uint32_t, std::uint64_t> attached_epoch_;   // robot -> epoch of its attachment here
  std::set<Subscription> held_;
  bool subscriptions_dirty_ = true;
  std::vector<NodePing> pings_;  // reused
  std::int64_t next_slow_tick_us_ = 0, next_health_us_ = 0;
  std::uint32_t summary_id_ = 0;
  FleetMeasurements measured_;
  std::unique_ptr<NatsLink> link_;  // last: its threads post into everything above
};

}  // namespace fogbot::server::cluster
