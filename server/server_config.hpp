#pragma once
// fogbot-server's configuration: what main builds from the flags and ServerNode runs with. The pure
// parts take their share of it (relay_config) and validate it again as its owners.
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "protocol/transport/endpoint.hpp"
#include "server/cluster/cluster_config.hpp"
#include "server/detect/offload_policy.hpp"
#include "server/ingress_policer.hpp"
#include "server/ibvs/pickup_controller.hpp"
#include "server/relay.hpp"
#include "server/vision/detector_config.hpp"
#include "server/vision/thread_priority.hpp"

namespace fogbot::server {

/// The pickup controller tuned to the simulated robot's grasp spot (docs/sim.md,
/// sim/scene_geometry.hpp): a 0.16 m tag seen from 0.45 m at 600 px focal length is 213.3 px wide.
ibvs::PickupConfig default_pickup();

/// Everything fogbot-server runs with; validate() checks it, ServerNode validates it again.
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
  /// A relay node of a fleet (--cluster, docs/fleet.md); nothing: the single server, which makes no
  /// NATS call at all.
  std::optional<cluster::ClusterConfig> cluster;
  /// Where a relay node's frames are detected (--detect-offload, docs/fleet.md "Detection workers");
  /// anything but never needs `cluster`.
  detect::OffloadConfig offload;
  /// The ingress policer in front of authentication (--police, docs/fleet.md "Rate policing").
  PolicerConfig policer;
};

/// The relay's share of the configuration.
RelayConfig relay_config(const ServerConfig& config);

/// The policer's configuration with its table size resolved (peers 0: max(4096, 2 x max_sessions)).
PolicerConfig policer_config(const ServerConfig& config);

/// Validates a configuration (throws std::invalid_argument naming the bad field).
void validate(const ServerConfig& config);

}  // namespace fogbot::server
