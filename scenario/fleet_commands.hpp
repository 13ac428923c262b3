#pragma once
// The command lines of a relay fleet on one machine (docs/fleet.md): nats-server's configuration
// file for each server of a JetStream cluster, and fogbot-server's flags as a relay node on it. The
// scenario harness, the system tests and the fleet benchmarks start their fleets from here, so that
// these are written in one place. Pure: text only; nothing is started here.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace fogbot::scenario {

/// The configuration file of NATS server `index` (server_name n<index+1>) of a cluster on 127.0.0.1:
/// its client port client_ports[index], a route port route_ports[index] and routes to every route
/// port (its own is ignored), JetStream with its store in `store` (small limits: a fleet's buckets
/// hold a few keys per robot).
std::string nats_server_config(std::size_t index, std::span<const std::uint16_t> client_ports,
                               std::span<const std::uint16_t> route_ports, const std::filesystem::path& store);

/// nats-server's arguments to run with that file.
std::vector<std::string> nats_server_args(const std::filesystem::path& config_file);

/// A line of nats-server's log that says the cluster can serve JetStream (a metadata leader exists).
bool nats_cluster_ready_line(const std::string& log_line);

/// "nats://127.0.0.1:P1,nats://127.0.0.1:P2,...": fogbot-server --cluster's value.
std::string nats_urls(std::span<const std::uint16_t> client_ports);

/// fogbot-server's arguments as relay node `node_id` on UDP port `udp_port`, with the key directory
/// `keys_dir` (every node's, robot's and operator's key) and the cluster `nats_urls`, its buckets
/// replicated on `replicas` servers.
std::vector<std::string> relay_node_args(std::uint32_t node_id, std::uint16_t udp_port, const std::string& keys_dir,
                                         const std::string& nats_urls, int replicas);

}  // namespace fogbot::scenario
