#include "scenario/trial_processes.hpp"

#include <signal.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <stdexcept>
#include <thread>

#include "scenario/fleet_commands.hpp"

namespace fogbot::scenario {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::chrono::milliseconds ms(double seconds) {
  return std::chrono::milliseconds(static_cast<int64_t>(std::max(0.0, seconds) * 1000.0));
}

std::string address(uint16_t port) { return "127.0.0.1:" + std::to_string(port); }

// "a,b,c" of the texts.
template <typename Range, typename Format>
std::string joined(const Range& items, Format format) {
  std::string text;
  for (const auto& item : items) {
    if (!text.empty()) text += ",";
    text += format(item);
  }
  return text;
}

bool file_has_line(const fs::path& path, bool (*matches)(const std::string&)) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (matches(line)) return true;
  }
  return false;
}

void write_file(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

std::string_view edge_scene(Kind kind, FailoverVariant variant) {
  switch (kind) {
    case Kind::static_pickup: return "static";
    case Kind::turned_pickup: return "turned";
    case Kind::anywhere_pickup: return "anywhere";
    case Kind::carrier_pickup: return "carrier";
    case Kind::teleop:
    case Kind::faults: return "empty";
    case Kind::failover: return variant == FailoverVariant::pickup ? "static" : "empty";
  }
  return "empty";
}

TrialProcesses::TrialProcesses(const HarnessConfig& config, fs::path folder, TrialPorts ports, uint64_t trial_seed,
                               const TrialLog& log, FailoverVariant variant)
    : config_(config), folder_(std::move(folder)), ports_(ports), seed_(trial_seed), log_(log), variant_(variant) {}

std::string TrialProcesses::program(const char* name) const { return (fs::path(config_.bin_dir) / name).string(); }



void TrialProcesses::keygen(int id, const char* role, const fs::path& out) {
  fs::create_directories(out.parent_path());
  ChildProcess p({"keygen", program("fogbot-keygen"),
                  {"--id", std::to_string(id), "--role", role, "--out", out.string()},
                  (folder_ / "keygen.log").string()});
  auto status = p.wait_for(std::chrono::seconds(10));
  if (!status || status->signaled || status->code != 0) {
    throw std::runtime_error("fogbot-keygen failed for " + out.string() + ": " +
                             (status ? describe(*status) : "timed out"));
  }
}

void TrialProcesses::make_keys() {
  keygen(kRobotId, "robot", robot_key());
  keygen(kOperatorId, "operator", operator_key());
}

void TrialProcesses::make_node_keys() {
  for (int id = 1; id <= kFleetNodes; ++id) {
    keygen(id, "server", folder_ / "keys" / ("node-" + std::to_string(id) + ".key"));
  }
}

fs::path TrialProcesses::robot_key() const { return folder_ / "keys" / ("robot-" + std::to_string(kRobotId) + ".key"); }

fs::path TrialProcesses::operator_key() const {
  return folder_ / "keys" / ("operator-" + std::to_string(kOperatorId) + ".key");
}

TrialProcess& TrialProcesses::spawn(const std::string& role, const std::string& binary, std::vector<std::string> args,
                                    bool main_console, bool with_report) {
  const int count = ++started_per_role_[role];
  const std::string name = count == 1 ? role : role + "#" + std::to_string(count);
  const std::string stem = count == 1 ? role : role + "-" + std::to_string(count);
  TrialProcess p;
  p.role = role;
  p.main_console = main_console;
  if (with_report) {
    p.report_path = (folder_ / (stem + ".json")).string();
    args.push_back("--report");
    args.push_back(*p.report_path);
  }
  if (config_.trace && (role == "server" || role == "edge")) {
    args.push_back("--trace");
    args.push_back((folder_ / (stem + ".trace.jsonl")).string());
  }
  const std::string path = binary.find('/') == std::string::npos ? program(binary.c_str()) : binary;
  p.process = std::make_unique<ChildProcess>(SpawnSpec{name, path, std::move(args), (folder_ / (stem + ".log")).string()});
  log_.line("started " + name + " (pid " + std::to_string(p.process->pid()) + ")");
  processes_.push_back(std::move(p));
  return processes_.back();
}

void TrialProcesses::start_server() {
  spawn("server", "fogbot-server",
        {"--listen", address(ports_.server), "--keys", (folder_ / "keys").string(), "--worker-priority",
         config_.server_worker_priority});
}

void TrialProcesses::start_nats(std::size_t index) {
  const std::string n = std::to_string(index + 1);
  const fs::path conf = folder_ / ("nats-" + n + ".conf");
  write_file(conf, nats_server_config(index, ports_.nats_client, ports_.nats_route, folder_ / ("nats-" + n + ".store")));
  // The configuration file says everything; the program is found on PATH (or /usr/sbin).
  std::string path = find_program(config_.nats_server);
  if (path.empty()) throw std::runtime_error("no executable " + config_.nats_server);
  spawn("nats", path, nats_server_args(conf), false, false);
}

void TrialProcesses::wait_for_nats_cluster(double timeout_s) {
  const auto end = Clock::now() + ms(timeout_s);
  while (Clock::now() < end) {
    // One of them logs that it became the JetStream metadata leader: the cluster can serve buckets.
    for (int i = 1; i <= kFleetNodes; ++i) {
      const fs::path log = folder_ / (i == 1 ? std::string("nats.log") : "nats-" + std::to_string(i) + ".log");
      if (file_has_line(log, nats_cluster_ready_line)) return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  throw std::runtime_error("the NATS cluster elected no JetStream leader within " + std::to_string(timeout_s) + " s");
}

void TrialProcesses::start_node(std::size_t index) {
  std::vector<std::string> args = relay_node_args(static_cast<uint32_t>(index + 1), ports_.nodes[index],
                                                  (folder_ / "keys").string(), nats_urls(ports_.nats_client), kFleetNodes);
  args.insert(args.end(), {"--worker-priority", config_.server_worker_priority});
  nodes_.at(index) = &spawn("server", "fogbot-server", std::move(args));
}

void TrialProcesses::start_edge() {
  const double duration_s = trial_timeout_s(config_) + 30;  // a safety net: an orphan ends by itself
  std::vector<std::string> args{"--key", robot_key().string(), "--scene", std::string(edge_scene(config_.kind, variant_)),
                                "--seed", std::to_string(seed_), "--duration-s",
                                std::to_string(static_cast<int>(duration_s)), "--camera-realism",
                                config_.camera_realism};
  if (fleet()) {
    // Every node through its own impaired hop, the robot's node (1) first.
    static_assert(kFleetNodes == 3, "the node ids below");
    args.insert(args.end(), {"--server", joined(ports_.edge_node_proxies, address), "--server-id", "1,2,3"});
  } else {
    args.insert(args.end(), {"--server", address(ports_.edge_proxy)});
  }
  spawn("edge", "fogbot-edge", std::move(args));
}

void TrialProcesses::start_console(const std::string& role, const std::string& script, uint16_t port,
                                   const fs::path& key, bool main_console) {
  const fs::path script_path = folder_ / (role + "-" + std::to_string(started_per_role_[role] + 1) + ".script");
  write_file(script_path, script);
  std::vector<std::string> args{"--key", key.string(), "--robot", std::to_string(kRobotId), "--script",
                                script_path.string(), "--headless"};
  if (fleet()) {
    // The operator's node (3) through `port`, then the others directly, should it fail.
    args.insert(args.end(), {"--server", address(port) + "," + address(ports_.nodes[0]) + "," + address(ports_.nodes[1]),
                             "--server-id", "3,1,2"});
  } else {
    args.insert(args.end(), {"--server", address(port)});
  }
  spawn(role, "fogbot-console", std::move(args), main_console);
}

TrialProcess* TrialProcesses::latest(const std::string& role) {
  for (auto it = processes_.rbegin(); it != processes_.rend(); ++it) {
    if (it->role == role) return &*it;
  }
  return nullptr;
}

TrialProcess* TrialProcesses::main_console() {
  for (auto it = processes_.rbegin(); it != processes_.rend(); ++it) {
    if (it->main_console) return &*it;
  }
  return nullptr;
}

void TrialProcesses::kill(TrialProcess& p) {
  p.sigkilled_by_us = true;
  p.process->send_signal(SIGKILL);
}

void TrialProcesses::terminate(TrialProcess& p) {
  if (!p.process->running()) return;
  p.terminated_by_us = true;
  p.process->send_signal(SIGTERM);
  p.process->wait_for(ms(config_.grace_s));
  if (p.process->running()) p.process->send_signal(SIGKILL);
  p.process->wait_for(std::chrono::seconds(5));
}

void TrialProcesses::stop_all() {
  // The programs first (consoles first, the server last), the NATS servers after them: a relay node
  // that stops flushes what it publishes to its cluster.
  for (const std::vector<const char*>& phase : {std::vector<const char*>{"intruder", "console", "edge", "server"},
                                                std::vector<const char*>{"nats"}}) {
    for (const char* role : phase) {
      for (auto& p : processes_) {
        if (p.role == role && p.process->running()) {
          p.terminated_by_us = true;
          p.process->send_signal(SIGTERM);
        }
      }
    }
    const auto grace_end = Clock::now() + ms(config_.grace_s);
    for (auto& p : processes_) {
      if (std::find(phase.begin(), phase.end(), p.role) == phase.end()) continue;
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(grace_end - Clock::now());
      if (!p.process->wait_for(std::max(left, std::chrono::milliseconds(0)))) {
        log_.line(p.process->name() + " ignored SIGTERM for " + std::to_string(config_.grace_s) + " s; SIGKILL");
        p.process->send_signal(SIGKILL);
        p.process->wait_for(std::chrono::seconds(5));
      }
    }
  }
}

void TrialProcesses::sample_memory() {
  for (auto& p : processes_) p.process->sample_memory();
}

std::vector<std::string> TrialProcesses::note_exits() {
  std::vector<std::string> unexpected;
  for (auto& p : processes_) {
    if (p.exit_noted) continue;
    const auto status = p.process->poll();
    if (!status) continue;
    p.exit_noted = true;
    log_.line(p.process->name() + " ended: " + describe(*status));
    const bool ours = p.sigkilled_by_us || p.terminated_by_us;
    if (!ours && (p.role == "server" || p.role == "edge" || p.role == "nats")) {
      unexpected.push_back(p.process->name() + " ended on its own: " + describe(*status));
    }
  }
  return unexpected;
}

}  // namespace fogbot::scenario
