#pragma once
// A relay fleet on 127.0.0.1 for system tests (docs/fleet.md): three nats-server processes with
// JetStream as one cluster (scenario::LocalNatsCluster), and fogbot-server relay nodes on it, from the
// command lines in scenario/fleet_commands.hpp. Tests that need it skip when this build's
// fogbot-server has no --cluster or nats-server is not installed.
#include <unistd.h>

#include <array>
#include <fstream>
#include <map>
#include <thread>

#include "scenario/fleet_commands.hpp"
#include "scenario/harness_config.hpp"
#include "scenario/local_fleet.hpp"
#include "tests/system/system_support.hpp"

namespace fogbot::systest {

inline std::string nats_program() { return scenario::find_program("nats-server"); }

/// Why the fleet cannot run here ("" when it can): no nats-server, or a fogbot-server without --cluster.
inline std::string fleet_unavailable() {
  if (nats_program().empty()) return "nats-server is not installed";
  const fs::path scratch = fs::temp_directory_path() / ("fogbot-server-help-" + std::to_string(::getpid()));
  return scenario::help_mentions(bin("fogbot-server"), "--cluster", scratch) ? "" : "this fogbot-server has no --cluster";
}

/// Three NATS servers and up to three relay nodes (ids 1..3), every key in keys/.
struct Fleet {
  static constexpr std::size_t kNodes = 3;
  KeyDir keys;
  scenario::LocalNatsCluster nats{keys.dir, nats_program(), kNodes};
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

  /// Starts the three NATS servers and waits (up to 15 s) for their JetStream leader.
  bool start_cluster() {
    nats.start_all();
    return nats.wait_ready(15s);
  }
  void start_node(std::size_t i) {
    const std::string n = std::to_string(i + 1);
    std::vector<std::string> args =
        scenario::relay_node_args(static_cast<std::uint32_t>(i + 1), node_port[i], keys.path("keys"), nats.urls(), 3);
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
    return out;
  }
};

}  // namespace fogbot::systest
