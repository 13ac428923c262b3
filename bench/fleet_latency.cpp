// fogbot-bench-fleet-latency: the one-way latency a relay fleet adds (docs/fleet.md): operator ->
// node A -> NATS cluster -> node B -> robot, against operator -> single node -> robot, both measured
// in the same run through the real programs on loopback.
//
// It starts three nats-server processes as one JetStream cluster (scenario::NatsCluster), relay
// nodes 1 and 2 on it
// (fogbot-server --cluster) and a plain fogbot-server, from the command lines of
// scenario/fleet_commands.hpp. This process plays two operators and two robots: operator 200 on node 1
// drives robot 100, which is attached to node 2 (the fleet path); operator 201 drives robot 101, both on
// the plain server (the baseline). Both operators send a drive every 20 ms in the same tick, in turns
// of which goes first. Arrival times are the kernel's (SO_TIMESTAMPNS on the robots' sockets), send
// times are taken just before the send; the machine's one monotonic clock serves both.
//
//   fogbot-bench-fleet-latency [seconds=10] [bin_dir=the build's bin/]
// Prints JSON: the one-way latency of each path (median, p90, p99, max), the fleet's added latency
// per percentile (fleet minus single), and the samples' counts; {"error": ...} and exit status 1 when
// the fleet cannot run (no nats-server, or its cluster did not become ready).
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/percentiles_json.hpp"
#include "protocol/transport/endpoint.hpp"
#include "scenario/fleet_commands.hpp"
#include "scenario/harness_config.hpp"
#include "scenario/nats_cluster.hpp"
#include "scenario/process.hpp"

#ifndef FOGBOT_BIN_DIR
#error "FOGBOT_BIN_DIR must be defined"
#endif

namespace {

using namespace fogbot;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using transport::udp;

nlohmann::json percentiles_us(const stats::Percentiles& p) {
  using stats::Stat;
  return stats::to_json(p, {Stat::median, Stat::p90, Stat::p99, Stat::max}, "_us");
}

/// One operator or robot of the bench: its key, its endpoint, the relay it speaks to.
struct Peer {
  protocol::KeyFile key;
  protocol::Keyring ring;
  std::unique_ptr<transport::Endpoint> endpoint;
  udp::endpoint relay;
  bool accepted = false;
};

/// The fleet and the baseline server, as child processes in `dir`, which goes with them unless a
/// failure's message points to its logs.
struct Processes {
  fs::path dir;
  bool keep_folder = false;
  std::vector<std::unique_ptr<scenario::ChildProcess>> all;
  void spawn(const std::string& name, const std::string& program, const std::vector<std::string>& args) {
    all.push_back(std::make_unique<scenario::ChildProcess>(
        scenario::SpawnSpec{name, program, args, (dir / (name + ".log")).string()}));
  }
  ~Processes() {
    for (auto it = all.rbegin(); it != all.rend(); ++it) (*it)->terminate(3000ms);
    if (!keep_folder) fs::remove_all(dir);
  }
};

int fail(const std::string& why) {
  std::cout << nlohmann::json{{"bench", "fleet_latency"}, {"error", why}}.dump(2) << "\n";
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  const std::string bin_dir = argc > 2 ? argv[2] : FOGBOT_BIN_DIR;
  if (!(seconds >= 2 && seconds <= 3600)) {
    std::cerr << "fogbot-bench-fleet-latency: seconds must be in 2..3600\n";
    return 2;
  }
  const std::string server = bin_dir + "/fogbot-server";
  const std::string nats = scenario::find_program("nats-server");
  Processes processes;
  processes.dir = fs::temp_directory_path() / ("fogbot-bench-fleet-" + std::to_string(::getpid()));
  fs::remove_all(processes.dir);
  fs::create_directories(processes.dir / "keys");
  if (nats.empty()) return fail("nats-server is not installed");

  // Keys: nodes 1 and 2 (role server), the fleet's operator 200 and robot 100, the baseline's 201 and 101.
  const auto key = [](std::uint32_t id, protocol::PeerRole role) { return protocol::KeyFile{id, role, protocol::generate_key()}; };
  for (const auto& k : {key(1, protocol::PeerRole::server), key(2, protocol::PeerRole::server)}) {
    protocol::write_key_file(processes.dir / "keys" / ("node-" + std::to_string(k.id) + ".key"), k, true);
  }
  // Before the peers: their endpoints are destroyed first, while the io_context they use is alive.
  transport::asio::io_context io;
  std::array<Peer, 4> peers;  // 0: operator 200, 1: robot 100 (fleet); 2: operator 201, 3: robot 101 (single)
  peers[0].key = key(200, protocol::PeerRole::operator_console);
  peers[1].key = key(100, protocol::PeerRole::robot);
  peers[2].key = key(201, protocol::PeerRole::operator_console);
  peers[3].key = key(101, protocol::PeerRole::robot);
  for (const Peer& p : peers) {
    protocol::write_key_file(processes.dir / "keys" / ("peer-" + std::to_string(p.key.id) + ".key"), p.key, true);
  }

  std::unique_ptr<scenario::NatsCluster> cluster;
  try {
    scenario::NatsClusterConfig config;
    config.program = nats;
    config.seed = static_cast<std::uint32_t>(::getpid());
    config.work_dir = processes.dir / "nats";
    config.keep_files = true;  // removed with the bench's folder
    cluster = std::make_unique<scenario::NatsCluster>(config);
  } catch (const std::exception& e) {
    return fail(e.what());
  }
  // Node 1, node 2, the single server.
  const std::array<std::uint16_t, 3> udp_ports{scenario::free_udp_port(), scenario::free_udp_port(),
                                               scenario::free_udp_port()};
  for (std::uint32_t id = 1; id <= 2; ++id) {
    auto args = scenario::relay_node_args(id, udp_ports[id - 1], (processes.dir / "keys").string(), cluster->urls(), 3);
    args.push_back("--no-view");
    processes.spawn("node-" + std::to_string(id), server, args);
  }
  processes.spawn("single", server,
                  {"--listen", "127.0.0.1:" + std::to_string(udp_ports[2]), "--keys", (processes.dir / "keys").string(),
                   "--server-id", "9", "--no-view"});
  std::this_thread::sleep_for(1500ms);

  const auto loopback = [](std::uint16_t port) { return udp::endpoint(transport::asio::ip::make_address("127.0.0.1"), port); };
  // The fleet's operator on node 1, its robot on node 2; the baseline's pair on the single server (id 9).
  const std::array<std::uint16_t, 4> relay_port{udp_ports[0], udp_ports[1], udp_ports[2], udp_ports[2]};
  const std::array<std::uint32_t, 4> relay_id{1, 2, 9, 9};
  std::array<std::vector<double>, 2> one_way_us;  // 0: fleet, 1: single
  std::vector<std::int64_t> sent_at(2 * 4096, 0);
  std::int64_t measure_from_us = 0;
  bool stamps_refused = false;
  for (std::size_t i = 0; i < peers.size(); ++i) {
    Peer& p = peers[i];
    p.relay = loopback(relay_port[i]);
    p.ring.add(relay_id[i], protocol::PeerRole::server, p.key.key);
    const bool robot = i % 2 == 1;
    const std::size_t path = i / 2;
    p.endpoint = std::make_unique<transport::Endpoint>(
        io, loopback(0), p.ring, p.key.id, [&, robot, path, pp = &p](const protocol::Packet& pk, const udp::endpoint&) {
          const std::int64_t t = transport::now_us();
          if (const auto* ack = std::get_if<protocol::HelloAck>(&pk.message)) pp->accepted = ack->result == protocol::HelloResult::accepted;
          if (const auto* ping = std::get_if<protocol::Ping>(&pk.message)) {
            pp->endpoint->send(pp->relay, pp->key.key, protocol::Pong{ping->ping_id, pk.header.send_time_us, t});
          }
          if (const auto* d = std::get_if<protocol::Drive>(&pk.message); d && robot && t >= measure_from_us) {
            const std::int64_t at = sent_at[path * 4096 + (d->origin_seq & 4095)];
            if (at > 0) one_way_us[path].push_back(static_cast<double>(pp->endpoint->receive_time_us() - at));
          }
        });
    if (robot && !p.endpoint->use_kernel_receive_time()) stamps_refused = true;
  }
  const std::uint64_t epoch = transport::wall_us();
  const auto hello = [&](std::size_t i) {
    const bool robot = i % 2 == 1;
    const protocol::Hello h{robot ? protocol::PeerRole::robot : protocol::PeerRole::operator_console,
                            robot ? 0 : peers[i + 1].key.id, "bench", robot ? epoch : 0};
    peers[i].endpoint->send(peers[i].relay, peers[i].key.key, h);
  };
  // Register, robots first, and let the nodes sync their clocks with the operators (pings at 4 Hz).
  std::uint64_t seq = 0;
  const auto drive_both = [&](bool fleet_first) {
    ++seq;
    for (std::size_t k = 0; k < 2; ++k) {
      const std::size_t path = fleet_first ? k : 1 - k;
      Peer& op = peers[path * 2];
      const std::int64_t t = transport::now_us();
      sent_at[path * 4096 + (seq & 4095)] = t;
      op.endpoint->send(op.relay, op.key.key, protocol::Drive{protocol::CommandSource::teleop, true, 300, 0.1F, 0.0F, 0.0F, seq, t});
    }
  };
  const auto run = [&](std::chrono::milliseconds d, bool drive) {
    const auto end = std::chrono::steady_clock::now() + d;
    auto next_drive = std::chrono::steady_clock::now();
    auto next_hello = next_drive;
    while (std::chrono::steady_clock::now() < end) {
      const auto now = std::chrono::steady_clock::now();
      if (now >= next_hello) {
        next_hello = now + 500ms;
        for (std::size_t i : {1U, 3U, 0U, 2U}) {
          if (!peers[i].accepted) hello(i);
        }
      }
      if (drive && now >= next_drive) {
        next_drive += 20ms;
        drive_both(seq % 2 == 0);
      }
      io.run_for(1ms);
      io.restart();
    }
  };
  run(3000ms, true);  // registration, clock sync, the first relayed drives
  measure_from_us = transport::now_us();
  run(std::chrono::milliseconds(static_cast<std::int64_t>(seconds * 1000)), true);

  if (stamps_refused) return fail("the kernel refused receive time stamps (SO_TIMESTAMPNS)");
  if (one_way_us[0].empty() || one_way_us[1].empty()) {
    processes.keep_folder = true;
    return fail("no drive arrived through the " + std::string(one_way_us[0].empty() ? "fleet" : "single") +
                " path (logs in " + processes.dir.string() + ")");
  }
  const stats::Percentiles fleet = stats::summarize(one_way_us[0]);
  const stats::Percentiles single = stats::summarize(one_way_us[1]);
  nlohmann::json out = {
      {"bench", "fleet_latency"},
      {"seconds", seconds},
      {"drives_sent", seq},
      {"fleet_one_way", percentiles_us(fleet)},
      {"single_one_way", percentiles_us(single)},
      {"fleet_added",
       {{"median_us", fleet.median - single.median},
        {"p90_us", fleet.p90 - single.p90},
        {"p99_us", fleet.p99 - single.p99},
        {"max_us", fleet.max - single.max}}},
      {"samples", {{"fleet", one_way_us[0].size()}, {"single", one_way_us[1].size()}}},
      {"path", "operator -> node 1 -> NATS cluster (3 servers) -> node 2 -> robot, against operator -> single server -> robot"},
  };
  std::cout << out.dump(2) << "\n";
  return 0;
}
