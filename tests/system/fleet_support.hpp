#pragma once
// A relay fleet on 127.0.0.1 for system tests (docs/fleet.md): three nats-server processes with
// JetStream as one cluster (scenario::NatsCluster, its files in the test's folder), and
// fogbot-server relay nodes on it, started as scenario::relay_node_args says.
#include <unistd.h>

#include <array>
#include <fstream>
#include <map>
#include <thread>

#include "scenario/fleet_commands.hpp"
#include "scenario/harness_config.hpp"
#include "scenario/nats_cluster.hpp"
#include "tests/system/system_support.hpp"

namespace fogbot::systest {

/// Three NATS servers and up to three relay nodes (ids 1..3), every key in keys/.
struct Fleet {
  static constexpr std::size_t kNodes = 3;
  KeyDir keys;
  std::unique_ptr<scenario::NatsCluster> nats;
  std::array<std::uint16_t, kNodes> node_port{};
  std::array<std::unique_ptr<scenario::ChildProcess>, kNodes> nodes;

  explicit Fleet(const std::string& name) : keys(name) {
    for (std::size_t i = 0; i < kNodes; ++i) {
      node_port[i] = free_port();
      const protocol::KeyFile node{static_cast<std::uint32_t>(i + 1), protocol::PeerRole::server, protocol::generate_key()};
      protocol::write_key_file(keys.dir / "keys" / ("node-" + std::to_string(i + 1) + ".key"), node, true);
    }
  }
  std::string node_address(std::size_t i) const { return "127.0.0.1:" + std::to_string(node_port[i]); }

  /// Starts the three NATS servers and waits (up to 15 s) until JetStream is ready on each; throws
  /// std::runtime_error (with the servers' logs) when it is not.
  void start_cluster() {
    scenario::NatsClusterConfig config;
    config.program = scenario::find_program("nats-server");
    config.servers = static_cast<int>(kNodes);
    config.seed = static_cast<std::uint32_t>(::getpid());
    config.work_dir = keys.dir / "nats";
    config.keep_files = true;  // removed with the test's folder; kept for a failure's logs
    config.name = "systest";
    nats = std::make_unique<scenario::NatsCluster>(config);
  }
  void start_node(std::size_t i) {
    const std::string n = std::to_string(i + 1);
    std::vector<std::string> args =
        scenario::relay_node_args(static_cast<std::uint32_t>(i + 1), node_port[i], keys.path("keys"), nats->urls(static_cast<int>(i)), 3);
    args.insert(args.end(), {"--no-view", "--report", keys.path("node-" + n + ".json")});
    nodes[i] = std::make_unique<scenario::ChildProcess>(
        scenario::SpawnSpec{"node-" + n, bin("fogbot-server"), args, keys.path("node-" + n + ".log")});
  }
  std::string logs() const {
    std::string out;
    for (const auto& entry : fs::directory_iterator(keys.dir)) {
      if (entry.path().extension() != ".log") continue;
      std::ifstream in(entry.path());
      out += "--- " + entry.path().filename().string() + "\n" + std::string(std::istreambuf_iterator<char>(in), {});
    }
    for (int i = 0; nats && i < nats->size(); ++i) out += "--- nats server " + std::to_string(i) + "\n" + nats->log_tail(i);
    return out;
  }
};

}  // namespace fogbot::systest
