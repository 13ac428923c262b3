#pragma once
// A relay node's share of the fleet (docs/fleet.md): which NATS servers it joins, the names of its
// subjects and buckets, how it reconnects, and the bounds of its queues. Validated once, by its
// owner (ClusterConfig::validate), when fogbot-server starts with --cluster. Pure.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace fogbot::server::cluster {

/// What kind of subject a NATS message travelled on (docs/fleet.md, "Subjects"): the report counts
/// traffic by it.
enum class SubjectKind : std::uint8_t {
  robot_down = 0,  // <prefix>.robot.<R>.down: operators' commands for robot R
  robot_up = 1,    // <prefix>.robot.<R>.up: robot R's traffic for operators on other nodes
  node = 2,        // <prefix>.node.<N>: ping and pong to node N
  health = 3,      // <prefix>.health.<N>: node N's 1 Hz summary of its robots
  detect = 4,      // <prefix>.detect.jobs (published) and <prefix>.detect.reply.<N> (received): detection workers
};
inline constexpr std::size_t kSubjectKinds = 5;
const char* to_string(SubjectKind kind);

/// The fleet's part of fogbot-server's configuration.
struct ClusterConfig {
  /// The NATS servers, each "nats://HOST:PORT"; cnats tries them in this order and reconnects to
  /// any of them.
  std::vector<std::string> servers;
  /// Starts every subject ("<prefix>.robot.10.down") and bucket ("<prefix>_attach") name, so that two
  /// fleets can share one NATS cluster. Letters, digits, '_' and '-' only (JetStream's bucket names).
  std::string prefix = "fogbot";
  /// JetStream replicas of the two buckets: 1..5, at most the servers of the NATS cluster.
  int replicas = 1;
  /// cnats' reconnection: the wait between attempts to one server, and the bytes published while
  /// disconnected that are kept and sent on reconnection (attempts are unlimited).
  int reconnect_wait_ms = 50;
  int reconnect_buffer_bytes = 8 << 20;
  /// How long one JetStream key-value operation may wait for its answer.
  int kv_timeout_ms = 2000;
  /// Bounds: messages waiting to be published, NATS messages and watch updates waiting for the
  /// network thread, key-value operations waiting for the worker.
  std::size_t publish_queue = 4096;
  std::size_t inbound_queue = 4096;
  std::size_t kv_queue = 256;
  /// Node-to-node pings (clock offsets) per peer, and the health summary's period.
  std::int64_t node_ping_period_us = 250'000;
  std::int64_t health_period_us = 1'000'000;
  /// A health summary older than this is no longer shown; a remote operator not heard for this long
  /// no longer receives its robot's traffic.
  std::int64_t health_stale_us = 3'000'000;
  std::int64_t remote_operator_timeout_us = 3'000'000;
  /// A pickup checkpoint older than this (by its writer's wall time) is not resumed.
  std::int64_t checkpoint_fresh_us = 5'000'000;

  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// "nats://HOST:PORT" with a host of letters, digits, '.', '-' or a bracketed IPv6 address, and a
/// port 1..65535. Throws std::invalid_argument naming the URL.
void check_server_url(const std::string& url);

/// Splits "nats://a:1,nats://b:2" at the commas (empty parts refused). Throws std::invalid_argument.
std::vector<std::string> split_server_list(const std::string& list);

/// The subjects and bucket names of one prefix.
std::string robot_down_subject(const std::string& prefix, std::uint32_t robot_id);
std::string robot_up_subject(const std::string& prefix, std::uint32_t robot_id);
std::string node_subject(const std::string& prefix, std::uint32_t node_id);
std::string health_subject(const std::string& prefix, std::uint32_t node_id);
/// Every node's health subject: "<prefix>.health.*".
std::string health_wildcard(const std::string& prefix);
std::string attach_bucket(const std::string& prefix);
std::string pickup_bucket(const std::string& prefix);
/// A robot's key in both buckets: "r<ROBOT>".
std::string robot_key(std::uint32_t robot_id);
/// The robot of a key "r<ROBOT>"; 0 when the key is not one.
std::uint32_t robot_of_key(const std::string& key);

}  // namespace fogbot::server::cluster
