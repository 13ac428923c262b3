#pragma once
// A relay fleet on 127.0.0.1 for system tests (docs/fleet.md): three nats-server processes with
// JetStream as one cluster, and fogbot-server relay nodes on it, from the command lines in
// scenario/fleet_commands.hpp. Tests that need it skip when this build's fogbot-server has no
// --cluster or nats-server is not installed.
#include <unistd.h>

#include <array>
#include <fstream>
#include <map>
#include <thread>

#include "scenario/fleet_commands.hpp"
#include "tests/system/system_support.hpp"

namespace fogbot::systest {

/// Why the fleet cannot run here ("" when it can): no nats-server, or a fogbot-server without --cluster.
inline std::string fleet_unavailable() {
  std::string nats;
  for (const char* candidate : {"/usr/sbin/nats-server", "/usr/bin/nats-server", "/usr/local/bin/nats-server"}) {
    if (access(candidate, X_OK) == 0) nats = candidate;
  }
  if (nats.empty()) return "nats-server is not installed";
  const fs::path help = fs::temp_directory_path() / ("fogbot-server-help-" + std::to_string(::getpid()));
  scenario::ChildProcess p(scenario::SpawnSpec{"help", bin("fogbot-server"), {"--help"}, help.string()});
  p.wait_for(5000ms);
  std::ifstream in(help);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  fs::remove(help);
  return text.find("--cluster") == std::string::npos ? "this fogbot-server has no --cluster" : "";
}

inline std::string nats_program() {
  for (const char* candidate : {"/usr/sbin/nats-server", "/usr/bin/nats-server", "/usr/local/bin/nats-server"}) {
    if (access(candidate, X_OK) == 0) return candidate;
  }
  return "nats-server";
}

/// Three NATS servers and up to three relay nodes (ids 1..3), every key in keys/.
struct Fleet {
  static constexpr std::size_t kNodes = 3;
  KeyDir keys;
  std::array<std::uint16_t, kNodes> nats_client{}, nats_route{}, node_port{};
  std::array<std::unique_ptr<scenario::ChildProcess>, kNodes> nats, nodes;

  explicit Fleet(const std::string& name) : keys(name) {
    for (std::size_t i = 0; i < kNodes; ++i) {
      nats_client[i] = free_port();
      nats_route[i] = free_port();
      node_port[i] = free_port();
      const protocol::KeyFile node{static_cast<std::uint32_t>(i + 1), protocol::PeerRole::server, protocol::generate_key()};
      protocol::write_key_file(keys.dir / "keys" / ("node-" + std::to_string(i + 1) + ".key"), node, true);
    }
  }
  std::string node_address(std::size_t i) const { return "127.0.0.1:" + std::to_string(node_port[i]); }

  void start_nats(std::size_t i) {
    const std::string n = std::to_string(i + 1);
    const fs::path conf = keys.dir / ("nats-" + n + ".conf");
    std::ofstream(conf) << scenario::nats_server_config(i, nats_client, nats_route, keys.dir / ("nats-" + n + ".store"));
    nats[i] = std::make_unique<scenario::ChildProcess>(
        scenario::SpawnSpec{"nats-" + n, nats_program(), scenario::nats_server_args(conf), keys.path("nats-" + n + ".log")});
  }
  /// Starts the three NATS servers and waits (up to 15 s) for their JetStream leader.
  bool start_cluster() {
    for (std::size_t i = 0; i < kNodes; ++i) start_nats(i);
    const auto end = std::chrono::steady_clock::now() + 15s;
    while (std::chrono::steady_clock::now() < end) {
      for (std::size_t i = 0; i < kNodes; ++i) {
        std::ifstream log(keys.path("nats-" + std::to_string(i + 1) + ".log"));
        for (std::string line; std::getline(log, line);) {
          if (scenario::nats_cluster_ready_line(line)) return true;
        }
      }
      std::this_thread::sleep_for(50ms);
    }
    return false;
  }
  void start_node(std::size_t i) {
    const std::string n = std::to_string(i + 1);
    std::vector<std::string> args = scenario::relay_node_args(static_cast<std::uint32_t>(i + 1), node_port[i],
                                                              keys.path("keys"), scenario::nats_urls(nats_client), 3);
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
