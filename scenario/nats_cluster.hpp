#pragma once
// A NATS cluster with JetStream on 127.0.0.1 for the fleet's system tests, the harness's failover
// scenario and the fleet benchmarks (docs/fleet.md): `servers` processes of Debian's nats-server,
// routed to each other, each with its own client, route and monitoring port and its own JetStream
// store folder under one work folder, which is removed afterwards. The constructor returns once
// every server's /healthz says JetStream is ready (a meta leader is elected); a server can be
// killed (SIGKILL) and started again on its store, as a test of the fleet's failure cases needs.
//
// The ports are a block of 3 * servers below the kernel's ephemeral range (where other processes'
// sockets could take them between the check and the start): client ports base..base+n-1, route
// ports base+n.., monitoring ports base+2n...
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "scenario/process.hpp"

namespace fogbot::scenario {

struct NatsClusterConfig {
  std::string program = "/usr/sbin/nats-server";
  int servers = 3;
  /// First port of the block; 0: pick_nats_base_port(servers, seed) chooses one free now.
  std::uint16_t base_port = 0;
  std::uint32_t seed = 0;
  /// Holds the store folders and the servers' logs; empty: a fresh folder in the temporary
  /// directory. Removed by the destructor either way (set keep_files to keep it).
  std::filesystem::path work_dir;
  bool keep_files = false;
  std::string name = "fogbot";  // the cluster's name; server i is "<name>-<i>"
  std::chrono::milliseconds ready_timeout{15'000};
  /// Throws std::invalid_argument naming the bad field: 1..9 servers, a missing program, ports
  /// beyond 65535 or in the ephemeral range.
  void validate() const;
};

/// A block of 3 * servers TCP ports on 127.0.0.1 that were free a moment ago, below the ephemeral
/// range, chosen from seed (different seeds try different blocks first). Throws std::runtime_error
/// when none is free.
std::uint16_t pick_nats_base_port(int servers, std::uint32_t seed);

class NatsCluster {
 public:
  /// Starts every server and waits until JetStream is ready on all of them. Throws
  /// std::invalid_argument (configuration) or std::runtime_error (a server did not start or did
  /// not become ready; the message holds the end of its log).
  explicit NatsCluster(NatsClusterConfig config);
  /// Kills (SIGKILL) the servers still running and removes the work folder.
  ~NatsCluster();
  NatsCluster(const NatsCluster&) = delete;
  NatsCluster& operator=(const NatsCluster&) = delete;

  [[nodiscard]] int size() const { return static_cast<int>(servers_.size()); }
  [[nodiscard]] std::uint16_t client_port(int server) const;
  /// "nats://127.0.0.1:PORT" of one server.
  [[nodiscard]] std::string url(int server) const;
  /// Every server's URL, comma-separated, starting with `first` (a client connects to the first it
  /// can, so this chooses its server): the form fogbot-server --cluster takes.
  [[nodiscard]] std::string urls(int first = 0) const;
  [[nodiscard]] std::vector<std::string> url_list(int first = 0) const;

  /// SIGKILL, as a crashed machine; waits until the process is gone.
  void kill(int server);
  /// Starts a killed server again on its own store folder (it rejoins the cluster).
  void start(int server);
  [[nodiscard]] bool running(int server);
  /// Whether every server not killed says ok at /healthz, waiting up to `timeout` (false at once
  /// when one ended by itself). After the loss of the meta leader this takes an election.
  bool wait_ready(std::chrono::milliseconds timeout);
  [[nodiscard]] const std::filesystem::path& work_dir() const { return config_.work_dir; }
  /// The server that leads JetStream's meta group, or a stream's group (a key-value bucket B is
  /// the stream "KV_B"), as the running servers' monitoring says; nothing while none is elected.
  /// Killing a leader costs JetStream an election: the worst case of a server's loss.
  [[nodiscard]] std::optional<int> meta_leader();
  [[nodiscard]] std::optional<int> stream_leader(const std::string& stream);
  /// The last lines of a server's log, for a failure message.
  [[nodiscard]] std::string log_tail(int server, std::size_t max_bytes = 2000) const;

 private:
  [[nodiscard]] SpawnSpec spec(int server) const;
  [[nodiscard]] std::optional<int> server_named(const std::string& name) const;
  [[nodiscard]] std::uint16_t route_port(int server) const;
  [[nodiscard]] std::uint16_t monitor_port(int server) const;

  NatsClusterConfig config_;
  std::vector<std::unique_ptr<ChildProcess>> servers_;
  std::vector<bool> killed_;  // by kill(), until start(): not waited for
};

/// A plain HTTP/1.0 GET of http://127.0.0.1:port<path> (the servers' monitoring): the status and the
/// body, or nothing when no answer came within timeout.
struct HttpReply {
  int status = 0;
  std::string body;
};
std::optional<HttpReply> http_get(std::uint16_t port, const std::string& path, std::chrono::milliseconds timeout);

/// Whether http://127.0.0.1:port/healthz answers 200 within timeout: JetStream is ready there.
bool nats_healthy(std::uint16_t monitor_port, std::chrono::milliseconds timeout);

}  // namespace fogbot::scenario
