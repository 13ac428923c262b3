// fogbot-bench-failover: how long a robot is without control when its relay node dies (docs/fleet.md),
// over many kills through the real programs, and the cluster's write stall as the relays report it.
//
// Mode fleet: it starts three nats-server processes as one JetStream cluster and relay nodes 1, 2 and
// 3 on it (scenario/fleet_commands.hpp), fogbot-edge (simulated robot, empty scene) with the node list
// 1,2, and plays an operator on node 3 that turns the robot in place at 50 Hz. Then, `kills` times, it
// kills -9 the node the robot is attached to (1, then 2, then 1 ...: the edge moves to the next of its
// list), waits for the robot to turn again and for the killed node to have exited (a killed process
// holds its port until its last thread is gone: seconds on a loaded machine), and restarts it. Then
// it kills -9 one NATS server (the first of every node's list) and restarts it, which stalls the
// cluster's writes for a while. Mode standalone: no cluster; nodes 1 and 2 are plain fogbot-servers with an operator on each,
// so a kill measures the edge's side of a failover alone (link time-out, hello, clock sync, the next
// drive), not the cluster's forwarding. The failover time of a kill runs from the kill to the first
// drive the edge obeyed through the new node (the edge report's relay attachments, on the machine's
// monotonic clock).
//
//   fogbot-bench-failover [kills=50] [mode=fleet|standalone] [bin_dir=the build's bin/]
// Prints JSON: the failover time's median, p99 and max (and every sample), the kills after which
// control did not come back, each kill's attachments (times from the kill), how long the killed nodes
// took to exit, restarts that did not stay up, and each relay node's report "cluster" section, its key-value write
// figures (the write stall as the node measured it: seen_us, longest_failing_ms) under "write_stall";
// {"error": ...} and exit status 1 when the fleet cannot run.
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <thread>

#include <nlohmann/json.hpp>

#include "common/percentiles_json.hpp"
#include "protocol/clock_sync.hpp"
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

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
}

int fail(const std::string& why) {
  std::cout << nlohmann::json{{"bench", "failover"}, {"error", why}}.dump(2) << "\n";
  return 1;
}

/// The operator on node 3: hello until accepted, pongs, a turn-in-place drive every 20 ms, and the
/// robot's last yaw rate from its telemetry.
class Operator {
 public:
  Operator(const protocol::KeyFile& key, const udp::endpoint& node, std::uint32_t node_id, std::uint32_t robot_id)
      : key_(key), node_(node), robot_id_(robot_id) {
    ring_.add(node_id, protocol::PeerRole::server, key.key);
    endpoint_ = std::make_unique<transport::Endpoint>(
        io_, udp::endpoint(transport::asio::ip::make_address("127.0.0.1"), 0), ring_, key.id,
        [this](const protocol::Packet& p, const udp::endpoint&) { on_packet(p); });
  }
  /// Runs the network for `d`, sending the drive every 20 ms.
  void run_for(std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      const std::int64_t t = transport::now_us();
      // A node that restarted knows nothing of us and says nothing: register again after a silence.
      if (accepted_ && t - last_heard_us_ > 1'000'000) accepted_ = false;
      if (!accepted_ && t >= next_hello_us_) {
        next_hello_us_ = t + 500'000;
        send(protocol::Hello{protocol::PeerRole::operator_console, robot_id_, "bench-failover"});
      }
      if (t >= next_drive_us_) {
        next_drive_us_ = t + 20'000;
        send(protocol::Drive{protocol::CommandSource::teleop, true, 300, 0.0F, 0.6F, 0.0F, ++seq_, t});
      }
      io_.run_for(2ms);
      io_.restart();
    }
  }
  /// The robot turns, as telemetry of the last 200 ms says.
  [[nodiscard]] bool sees_turning() const {
    return transport::now_us() - last_telemetry_us_ < 200'000 && std::abs(yaw_radps_) > 0.3;
  }

 private:
  void send(const protocol::Message& m) { endpoint_->send(node_, key_.key, m); }
  void on_packet(const protocol::Packet& p) {
    last_heard_us_ = transport::now_us();
    if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) accepted_ = ack->result == protocol::HelloResult::accepted;
    if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) {
      send(protocol::Pong{ping->ping_id, p.header.send_time_us, transport::now_us()});
    }
    if (const auto* t = std::get_if<protocol::Telemetry>(&p.message)) {
      yaw_radps_ = t->yaw_rate_radps;
      last_telemetry_us_ = transport::now_us();
    }
  }
  transport::asio::io_context io_;
  protocol::KeyFile key_;
  udp::endpoint node_;
  std::uint32_t robot_id_;
  protocol::Keyring ring_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  bool accepted_ = false;
  std::uint64_t seq_ = 0;
  std::int64_t next_hello_us_ = 0, next_drive_us_ = 0;
  double yaw_radps_ = 0;
  std::int64_t last_telemetry_us_ = 0;
  std::int64_t last_heard_us_ = 0;
};

/// Every operator in turn, a few milliseconds each.
struct Drivers {
  std::vector<std::unique_ptr<Operator>> all;
  void run_for(std::chrono::milliseconds d) {
    const auto end = std::chrono::steady_clock::now() + d;
    while (std::chrono::steady_clock::now() < end) {
      for (auto& op : all) op->run_for(4ms);
    }
  }
  [[nodiscard]] bool turning() const {
    return std::any_of(all.begin(), all.end(), [](const auto& op) { return op->sees_turning(); });
  }
  bool run_until_turning(std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      if (turning()) return true;
      run_for(10ms);
    }
    return turning();
  }
};

}  // namespace

int main(int argc, char** argv) {
  const int kills = argc > 1 ? std::atoi(argv[1]) : 50;
  const std::string mode = argc > 2 ? argv[2] : "fleet";
  const std::string bin_dir = argc > 3 ? argv[3] : FOGBOT_BIN_DIR;
  if (kills < 1 || kills > 10000) {
    std::cerr << "fogbot-bench-failover: kills must be in 1..10000\n";
    return 2;
  }
  if (mode != "fleet" && mode != "standalone") {
    std::cerr << "fogbot-bench-failover: mode must be fleet or standalone, not " << mode << "\n";
    return 2;
  }
  const bool fleet = mode == "fleet";
  const fs::path dir = fs::temp_directory_path() / ("fogbot-bench-failover-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "keys");
  // The folder goes at exit, unless a failure's message points to its logs.
  bool keep_folder = false;
  struct RemoveFolder {
    const fs::path& dir;
    const bool& keep;
    ~RemoveFolder() {
      if (!keep) fs::remove_all(dir);
    }
  } remove_folder{dir, keep_folder};
  const std::string server = bin_dir + "/fogbot-server";
  const std::string nats = scenario::find_program("nats-server");
  if (fleet && nats.empty()) return fail("nats-server is not installed");
  const auto key = [](std::uint32_t id, protocol::PeerRole role) { return protocol::KeyFile{id, role, protocol::generate_key()}; };
  const protocol::KeyFile robot = key(100, protocol::PeerRole::robot), op = key(200, protocol::PeerRole::operator_console);
  protocol::write_key_file(dir / "keys/robot.key", robot, true);
  protocol::write_key_file(dir / "keys/operator.key", op, true);
  for (std::uint32_t id = 1; id <= 3; ++id) {
    protocol::write_key_file(dir / "keys" / ("node-" + std::to_string(id) + ".key"), key(id, protocol::PeerRole::server), true);
  }

  std::array<std::uint16_t, 3> node_port{};
  for (auto& port : node_port) port = scenario::free_udp_port();
  std::unique_ptr<scenario::NatsCluster> cluster;
  std::array<std::unique_ptr<scenario::ChildProcess>, 3> nodes;
  std::array<int, 3> node_runs{};
  const auto node_report = [&](std::size_t i, int run) {
    return dir / ("node-" + std::to_string(i + 1) + "-" + std::to_string(run) + ".json");
  };
  const auto start_node = [&](std::size_t i) {
    const std::uint32_t id = static_cast<std::uint32_t>(i + 1);
    std::vector<std::string> args =
        fleet ? scenario::relay_node_args(id, node_port[i], (dir / "keys").string(), cluster->urls(), 3)
              : std::vector<std::string>{"--listen", "127.0.0.1:" + std::to_string(node_port[i]), "--server-id",
                                         std::to_string(id), "--keys", (dir / "keys").string()};
    ++node_runs[i];
    args.insert(args.end(), {"--no-view", "--report", node_report(i, node_runs[i]).string()});
    nodes[i] = std::make_unique<scenario::ChildProcess>(scenario::SpawnSpec{
        "node-" + std::to_string(i + 1), server, args, (dir / ("node-" + std::to_string(i + 1) + ".log")).string()});
  };
  if (fleet) {
    try {
      scenario::NatsClusterConfig config;
      config.program = nats;
      config.seed = static_cast<std::uint32_t>(::getpid());
      config.work_dir = dir / "nats";
      config.keep_files = true;  // removed with the bench's folder, unless a failure keeps it
      cluster = std::make_unique<scenario::NatsCluster>(config);
    } catch (const std::exception& e) {
      return fail(e.what());
    }
  }
  const std::size_t node_count = fleet ? 3 : 2;
  for (std::size_t i = 0; i < node_count; ++i) start_node(i);
  std::this_thread::sleep_for(1500ms);
  const auto address = [&](std::size_t i) { return "127.0.0.1:" + std::to_string(node_port[i]); };
  scenario::ChildProcess edge(scenario::SpawnSpec{
      "edge", bin_dir + "/fogbot-edge",
      {"--server", address(0) + "," + address(1), "--server-id", "1,2", "--key", (dir / "keys/robot.key").string(),
       "--scene", "empty", "--report", (dir / "edge.json").string()},
      (dir / "edge.log").string()});
  Drivers driver;
  if (fleet) {
    driver.all.push_back(std::make_unique<Operator>(op, transport::parse_endpoint(address(2)), 3, robot.id));
  } else {
    for (std::uint32_t id = 1; id <= 2; ++id) {
      driver.all.push_back(std::make_unique<Operator>(op, transport::parse_endpoint(address(id - 1)), id, robot.id));
    }
  }
  if (!driver.run_until_turning(20s)) {
    keep_folder = true;
    return fail("the robot never turned through the fleet (logs in " + dir.string() + ")");
  }

  std::vector<double> kill_mono_s, exit_s;
  int not_turning_again = 0, restarts_failed = 0;
  for (int k = 0; k < kills; ++k) {
    const std::size_t victim = static_cast<std::size_t>(k % 2);  // the edge moves 1 -> 2 -> 1 ...
    driver.run_for(1000ms);
    kill_mono_s.push_back(static_cast<double>(transport::now_us()) * 1e-6);
    nodes[victim]->send_signal(SIGKILL);
    // The killed node holds its port until its last thread has exited, which on a loaded machine
    // can take seconds: its successor starts only then, and must still be running 2.5 s later, or
    // it is started again.
    std::optional<double> exited_s;
    const auto note_exit = [&] {
      if (!exited_s && !nodes[victim]->running()) {
        exited_s = static_cast<double>(transport::now_us()) * 1e-6 - kill_mono_s.back();
      }
    };
    const auto kill_time = std::chrono::steady_clock::now();
    bool turning_again = false;
    while (std::chrono::steady_clock::now() - kill_time < 30s) {
      driver.run_for(20ms);
      note_exit();
      // The window expires first (it stops turning), then control comes back within 6 s or not.
      const auto since = std::chrono::steady_clock::now() - kill_time;
      if (since >= 300ms && since < 6300ms && !turning_again) turning_again = driver.turning();
      if (exited_s && (turning_again || since >= 6300ms)) break;
    }
    if (!turning_again) ++not_turning_again;
    if (!exited_s) {
      keep_folder = true;
      return fail("node " + std::to_string(victim + 1) + " did not exit within 30 s of its SIGKILL (logs in " +
                  dir.string() + ")");
    }
    exit_s.push_back(*exited_s);
    for (int attempt = 0;; ++attempt) {
      start_node(victim);
      driver.run_for(2500ms);  // the restarted node joins the cluster before it is needed again
      if (nodes[victim]->running()) break;
      ++restarts_failed;
      if (attempt == 2) {
        keep_folder = true;
        return fail("node " + std::to_string(victim + 1) + " did not start again (logs in " + dir.string() + ")");
      }
    }
  }
  // The write stall: one NATS server of three dies and comes back.
  const double nats_kill_mono_s = static_cast<double>(transport::now_us()) * 1e-6;
  if (fleet) {
    cluster->kill(0);
    driver.run_for(6000ms);
    cluster->start(0);
    driver.run_for(4000ms);
  }

  edge.terminate(5000ms);
  for (auto& node : nodes) {
    if (node) node->terminate(5000ms);
  }
  const nlohmann::json edge_report = read_json(dir / "edge.json");
  if (!edge_report.is_object() || !edge_report.contains("relay")) return fail("no edge report with a relay section");

  // Each kill's failover: from the kill to the first drive obeyed through an attachment begun after it.
  std::vector<double> failover_s;
  nlohmann::json per_kill = nlohmann::json::array();
  int not_back = 0;
  const auto& attachments = edge_report["relay"]["attachments"];
  const auto after = [](const nlohmann::json& t, double at) {
    return t.is_number() ? nlohmann::json(t.get<double>() - at) : nlohmann::json();
  };
  for (std::size_t k = 0; k < kill_mono_s.size(); ++k) {
    const double at = kill_mono_s[k];
    const double next = k + 1 < kill_mono_s.size() ? kill_mono_s[k + 1] : nats_kill_mono_s;
    nlohmann::json entry = {{"kill_mono_s", at}};
    // Every attachment the edge began before the next kill, its times counted from this one: a slow
    // failover shows whether the hello went unanswered, or was accepted and no drive came.
    nlohmann::json tried = nlohmann::json::array();
    for (const auto& a : attachments) {
      if (!a["started_mono_s"].is_number() || a["started_mono_s"].get<double>() < at) continue;
      if (a["started_mono_s"].get<double>() >= next) break;
      tried.push_back({{"node", a["node"]},
                       {"started_s", after(a["started_mono_s"], at)},
                       {"accepted_s", after(a["accepted_mono_s"], at)},
                       {"first_drive_s", after(a["first_drive_mono_s"], at)}});
      if (entry.contains("failover_s") || !a["first_drive_mono_s"].is_number()) continue;
      entry["to_node"] = a["node"];
      entry["failover_s"] = a["first_drive_mono_s"].get<double>() - at;
      failover_s.push_back(entry["failover_s"].get<double>());
    }
    entry["attachments"] = tried;
    if (!entry.contains("failover_s")) ++not_back;
    per_kill.push_back(entry);
  }
  using stats::Stat;
  nlohmann::json clusters = nlohmann::json::object(), stalls = nlohmann::json::object();
  for (std::size_t i = 0; i < node_count; ++i) {
    const nlohmann::json report = read_json(node_report(i, node_runs[i]));
    const std::string name = "node-" + std::to_string(i + 1);
    if (!report.is_object() || !report.contains("cluster")) continue;
    clusters[name] = report["cluster"];
    // The key-value writes as the node's network thread saw them (queued to result), and the longest
    // run of failing writes: the NATS server's kill stalls them while JetStream elects a leader.
    const nlohmann::json& kv = report["cluster"].value("kv", nlohmann::json::object());
    stalls[name] = {{"attach_writes", kv.value("attach_writes", nlohmann::json())},
                    {"pickup_writes", kv.value("pickup_writes", nlohmann::json())}};
  }
  nlohmann::json out = {
      {"bench", "failover"},
      {"mode", mode},
      {"kills", kills},
      {"failover_s", stats::to_json(stats::summarize(failover_s), {Stat::median, Stat::p99, Stat::max})},
      {"not_back", not_back},
      {"not_turning_again_within_6s", not_turning_again},
      {"killed_node_exit_s", stats::to_json(stats::summarize(exit_s), {Stat::median, Stat::p99, Stat::max})},
      {"restarts_failed", restarts_failed},
      {"per_kill", per_kill},
      {"window_expiries", edge_report.value("window_expiries", 0)},
      {"fell", edge_report.value("fell", false)},
      {"nats_server_killed_at_mono_s", fleet ? nlohmann::json(nats_kill_mono_s) : nlohmann::json()},
      {"write_stall", stalls},
      {"cluster", clusters},
  };
  std::cout << out.dump(2) << "\n";
  return 0;
}
