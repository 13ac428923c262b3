// fogbot-bench-fleet-scale: how a relay fleet holds up as robots are added (docs/fleet.md, "Scale").
//
// For each fleet size (1, 2 or 3 relay nodes) it starts the nodes (one plain fogbot-server for 1;
// fogbot-server --cluster nodes on a three-server NATS cluster, scenario::NatsCluster, for 2 and 3),
// then adds emulated robots (sim::EmulatedRobot: hello, telemetry at 10 Hz, drive echo; each its own
// key and its own UDP socket, all in this process on one io_context) up to each robot count in turn,
// robot i on node i mod nodes. `driven` operators (one per robot, robots 0..driven-1) send a drive
// every 20 ms; operator k speaks to its robot's own node ("local") or the next node ("cross": through
// NATS). Each operator sends the same drive, in the same tick, to a baseline socket of this process
// directly, in turns of which goes first: the added one-way latency is relay path minus direct path,
// percentile by percentile, both with kernel receive stamps (SO_TIMESTAMPNS) against send times taken
// just before the send, on the one monotonic clock.
//
// Per robot count, over the measured window: the relay nodes' CPU (utime + stime from /proc/PID/stat)
// per robot, their resident memory above what they held before the first robot (VmRSS) per robot, the
// NATS servers' and this process's CPU, and how late this process's 20 ms drive ticks were (when this
// process cannot keep up, the figures measure it, not the relay).
// With a flood rate each count gets a second window in which one undriven robot also sends telemetry
// at flood_hz: its p99 is compared with the first window's. `flood` is HZ or HZxPAIRS: PAIRS steady and
// flood windows taken in turn (steady, flood, steady, flood, ...), so that the comparison is of two
// sets of windows measured alternately in one run, with their medians and spreads ("flood_pairs").
//
// With streaming=N, robots driven+1 .. driven+N (not driven, not the flood's) also stream a recorded
// camera stream (sim/emulator/frame_recording.hpp; the build's data/approach_30.fbrec unless
// recording=PATH) at 15 Hz to their node, which detects tags on it, and an operator per streaming
// robot counts the detections that come back: each count gets a third window with the streams on
// ("streaming"), beside the steady one without, and the nodes' CPU per streaming robot (the
// windows' difference), frames and detections per second and the robots served (90 % of their
// frames detected). With detectors=K (2 or 3 nodes: a cluster) the nodes run --detect-offload auto
// and K fogbot-detector workers serve them (docs/fleet.md, "Detection workers"); their CPU is
// reported beside the nodes'.
//
//   fogbot-bench-fleet-scale [nodes=1,2,3] [robots=50,200,500,1000] [driven=20] [seconds=10]
//                            [path=local|cross] [flood=0|HZ|HZxPAIRS] [priority=normal|realtime]
//                            [bin_dir=the build's bin/] [police=on|off|both|bothxROUNDS]
//                            [streaming=N] [recording=PATH] [detectors=K]
// (streaming=, recording= and detectors= may stand anywhere among the arguments.)
// priority is the nodes' --net-priority (realtime: their network thread at SCHED_FIFO, as a
// deployment runs them, docs/fleet.md). After the priority, the arguments may be given as
// bin_dir=DIR and police=...; a bare 8th argument is the bin_dir. police is the nodes' --police (the
// ingress policer, on by default); both runs each fleet size with it off, then on (bothxROUNDS:
// ROUNDS times in turn, off first), every fleet freshly started, and adds "police_comparison": per
// setting, the flooded and steady windows' added p99 and the nodes' CPU over all rounds.
// Prints JSON, one entry per (nodes, robots) point; {"error": ...} and exit status 1 when a fleet
// cannot run.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "bench/emulated_fleet.hpp"
#include "common/percentiles_json.hpp"
#include "protocol/transport/endpoint.hpp"
#include "scenario/fleet_commands.hpp"
#include "scenario/harness_config.hpp"
#include "scenario/nats_cluster.hpp"
#include "scenario/process.hpp"
#include "sim/emulator/emulated_robot.hpp"
#include "sim/emulator/frame_recording.hpp"

#if !defined(FOGBOT_BIN_DIR) || !defined(FOGBOT_RECORDING)
#error "FOGBOT_BIN_DIR and FOGBOT_RECORDING must be defined"
#endif

namespace {

using namespace fogbot;
using namespace std::chrono_literals;
namespace fs = std::filesystem;
using transport::udp;

constexpr std::uint32_t kFirstRobotId = 10'000;
constexpr std::uint32_t kFirstOperatorId = 50'000;
constexpr std::uint32_t kBaselineId = 90'000;
constexpr std::uint32_t kFirstWatcherId = 95'000;
constexpr std::size_t kSeqRing = 4096;

std::vector<std::size_t> parse_list(const std::string& text) {
  std::vector<std::size_t> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) out.push_back(static_cast<std::size_t>(std::stoul(item)));
  return out;
}

double rss_kib(pid_t pid) {
  const auto m = scenario::read_proc_status(pid);
  return m ? static_cast<double>(m->vm_rss_kib) : 0.0;
}

nlohmann::json percentiles_us(const stats::Percentiles& p) {
  using stats::Stat;
  return stats::to_json(p, {Stat::median, Stat::p90, Stat::p99, Stat::max}, "_us");
}

/// One emulated robot: the pure state machine and its socket.
using RobotPeer = bench::EmulatedRobotPeer;

/// One operator: hello until accepted, a drive every 20 ms, pongs to the node's pings.
struct OperatorPeer {
  protocol::KeyFile key;
  protocol::Keyring ring;
  std::unique_ptr<transport::Endpoint> endpoint;
  udp::endpoint node;
  std::uint32_t robot_id = 0;
  bool accepted = false;
  std::vector<std::int64_t> relay_sent_at = std::vector<std::int64_t>(kSeqRing, 0);
  std::vector<std::int64_t> direct_sent_at = std::vector<std::int64_t>(kSeqRing, 0);
};

/// The processes of one fleet, in `dir`, which goes with them unless a failure points to its logs.
struct Processes {
  fs::path dir;
  bool keep_folder = false;
  std::vector<std::unique_ptr<scenario::ChildProcess>> nodes;
  std::vector<std::unique_ptr<scenario::ChildProcess>> detectors;
  std::unique_ptr<scenario::NatsCluster> cluster;
  ~Processes() {
    for (auto& d : detectors) d->terminate(3000ms);
    for (auto it = nodes.rbegin(); it != nodes.rend(); ++it) (*it)->terminate(3000ms);
    cluster.reset();
    if (!keep_folder) fs::remove_all(dir);
  }
};

struct Options {
  std::vector<std::size_t> node_counts{1, 2, 3};
  std::vector<std::size_t> robot_counts{50, 200, 500, 1000};
  std::size_t driven = 20;
  double seconds = 10;
  bool cross = false;
  double flood_hz = 0;
  std::size_t flood_pairs = 1;  // steady and flood windows taken in turn, per robot count
  bool realtime = false;
  std::string bin_dir = FOGBOT_BIN_DIR;
  std::size_t streaming = 0;  // robots streaming recorded frames, in a window of their own
  std::string recording = FOGBOT_RECORDING;
  std::shared_ptr<const sim::FrameRecording> frames;
  std::size_t detectors = 0;  // fogbot-detector workers (a cluster only); the nodes offload on auto
  std::vector<std::string> police{"on"};  // the nodes' --police, one fleet of each size per entry, in turn
};

constexpr double kStreamHz = 15.0;

/// What one measured window gathered.
struct Window {
  std::vector<double> relay_us, direct_us, tick_late_us;
  std::vector<double> node_cpu_s, nats_cpu_s;
  double detectors_cpu_s = 0;
  double self_cpu_s = 0, wall_s = 0;
  std::uint64_t drives_sent = 0, telemetry_sent = 0, telemetry_late = 0, flood_sent = 0;
  std::uint64_t frames_sent = 0;
};

/// One fleet of `nodes` relay nodes and the emulated robots and operators that use it.
class FleetRun {
 public:
  FleetRun(const Options& options, std::size_t nodes, std::string police)
      : options_(options), nodes_(nodes), police_(std::move(police)) {}

  /// Starts the fleet; an error message, or empty.
  std::string start() {
    processes_.dir = fs::temp_directory_path() /
                     ("fogbot-bench-scale-" + std::to_string(::getpid()) + "-" + std::to_string(nodes_));
    fs::remove_all(processes_.dir);
    fs::create_directories(processes_.dir / "keys");
    const fs::path keys = processes_.dir / "keys";
    const auto key = [](std::uint32_t id, protocol::PeerRole role) {
      return protocol::KeyFile{id, role, protocol::generate_key()};
    };
    for (std::uint32_t n = 1; n <= nodes_; ++n) {
      protocol::write_key_file(keys / ("node-" + std::to_string(n) + ".key"), key(n, protocol::PeerRole::server), true);
    }
    std::size_t most = 0;
    for (std::size_t r : options_.robot_counts) most = std::max(most, r);
    robots_.resize(most);
    for (std::size_t i = 0; i < most; ++i) {
      robots_[i].key = key(kFirstRobotId + static_cast<std::uint32_t>(i), protocol::PeerRole::robot);
      protocol::write_key_file(keys / ("robot-" + std::to_string(robots_[i].key.id) + ".key"), robots_[i].key, true);
    }
    operators_.resize(std::min(options_.driven, most));
    for (std::size_t k = 0; k < operators_.size(); ++k) {
      operators_[k].key = key(kFirstOperatorId + static_cast<std::uint32_t>(k), protocol::PeerRole::operator_console);
      operators_[k].robot_id = kFirstRobotId + static_cast<std::uint32_t>(k);
      protocol::write_key_file(keys / ("operator-" + std::to_string(operators_[k].key.id) + ".key"), operators_[k].key, true);
    }
    watchers_.resize(std::min(options_.streaming, most > first_streaming() ? most - first_streaming() : 0));
    for (std::size_t k = 0; k < watchers_.size(); ++k) {
      watchers_[k].key = key(kFirstWatcherId + static_cast<std::uint32_t>(k), protocol::PeerRole::operator_console);
      protocol::write_key_file(keys / ("watcher-" + std::to_string(watchers_[k].key.id) + ".key"), watchers_[k].key, true);
    }
    std::string cluster_urls;
    if (nodes_ > 1) {
      const std::string nats = scenario::find_program("nats-server");
      if (nats.empty()) return "nats-server is not installed";
      try {
        scenario::NatsClusterConfig config;
        config.program = nats;
        config.seed = static_cast<std::uint32_t>(::getpid()) + static_cast<std::uint32_t>(nodes_);
        config.work_dir = processes_.dir / "nats";
        config.keep_files = true;
        processes_.cluster = std::make_unique<scenario::NatsCluster>(config);
        cluster_urls = processes_.cluster->urls();
      } catch (const std::exception& e) {
        return e.what();
      }
    }
    const std::string server = options_.bin_dir + "/fogbot-server";
    const std::string max_sessions = std::to_string(most + operators_.size() + watchers_.size() + 64);
    for (std::uint32_t n = 1; n <= nodes_; ++n) {
      const std::uint16_t port = scenario::free_udp_port();
      node_addresses_.emplace_back(transport::asio::ip::make_address("127.0.0.1"), port);
      std::vector<std::string> args =
          nodes_ > 1 ? scenario::relay_node_args(n, port, keys.string(), cluster_urls, 3)
                     : std::vector<std::string>{"--listen", "127.0.0.1:" + std::to_string(port), "--keys", keys.string(),
                                                "--server-id", "1"};
      if (options_.realtime) args.insert(args.end(), {"--net-priority", "realtime"});
      if (options_.detectors > 0 && nodes_ > 1) args.insert(args.end(), {"--detect-offload", "auto"});
      args.insert(args.end(), {"--police", police_});
      for (const char* extra : {"--no-view", "--max-sessions"}) args.emplace_back(extra);
      args.push_back(max_sessions);
      args.insert(args.end(), {"--report", (processes_.dir / ("node-" + std::to_string(n) + ".json")).string()});
      processes_.nodes.push_back(std::make_unique<scenario::ChildProcess>(scenario::SpawnSpec{
          "node-" + std::to_string(n), server, args, (processes_.dir / ("node-" + std::to_string(n) + ".log")).string()}));
    }
    for (std::size_t w = 1; nodes_ > 1 && w <= options_.detectors; ++w) {
      const std::string name = "detector-" + std::to_string(w);
      processes_.detectors.push_back(std::make_unique<scenario::ChildProcess>(scenario::SpawnSpec{
          name, options_.bin_dir + "/fogbot-detector",
          {"--nats", cluster_urls, "--keys", keys.string(), "--worker-id", std::to_string(w)},
          (processes_.dir / (name + ".log")).string()}));
    }
    std::this_thread::sleep_for(1500ms);
    for (auto& node : processes_.nodes) {
      if (!node->running()) {
        processes_.keep_folder = true;
        return "a relay node did not start (logs in " + processes_.dir.string() + ")";
      }
      rss_before_kib_.push_back(rss_kib(node->pid()));
    }
    // The baseline socket: every operator's drive also comes here directly.
    for (const OperatorPeer& op : operators_) baseline_ring_.add(op.key.id, protocol::PeerRole::operator_console, op.key.key);
    baseline_ = std::make_unique<transport::Endpoint>(
        io_, loopback(0), baseline_ring_, kBaselineId, [this](const protocol::Packet& p, const udp::endpoint&) {
          const auto* d = std::get_if<protocol::Drive>(&p.message);
          const std::size_t k = p.header.sender_id - kFirstOperatorId;
          if (d == nullptr || k >= operators_.size() || !measuring_) return;
          const std::int64_t at = operators_[k].direct_sent_at[d->origin_seq % kSeqRing];
          if (at > 0) window_.direct_us.push_back(static_cast<double>(baseline_->receive_time_us() - at));
        });
    if (!baseline_->use_kernel_receive_time()) return "the kernel refused receive time stamps (SO_TIMESTAMPNS)";
    for (std::size_t k = 0; k < operators_.size(); ++k) add_operator(k);
    return {};
  }

  /// Adds robots up to `count`, waits for their sessions, then measures one window (and a flood
  /// window when asked). Returns the point's JSON.
  nlohmann::json measure(std::size_t count) {
    const std::int64_t now = transport::now_us();
    for (std::size_t i = active_; i < count; ++i) add_robot(i, now, i - active_);
    active_ = count;
    // Registration: every robot accepted (or 15 s), then 2 s for clock syncs and the first drives.
    const auto deadline = std::chrono::steady_clock::now() + 15s;
    while (accepted_robots() < count && std::chrono::steady_clock::now() < deadline) run(200ms);
    run(2000ms);
    nlohmann::json point = {{"nodes", nodes_}, {"police", police_}, {"robots", count}, {"robots_accepted", accepted_robots()},
                            {"driven", operators_.size()},
                            {"operators_accepted", static_cast<std::size_t>(std::count_if(
                                operators_.begin(), operators_.end(), [](const OperatorPeer& o) { return o.accepted; }))}};
    point["steady"] = window_json(measured(false), count);
    if (streaming_robots() > 0) point["streaming"] = streaming_json(point["steady"], count);
    if (options_.flood_hz > 0 && count > operators_.size()) {
      point["flood"] = window_json(measured(true), count);
      if (options_.flood_pairs > 1) point["flood_pairs"] = flood_pairs_json(point, count);
    }
    return point;
  }

  /// The further steady and flood windows, taken in turn after the first pair, and the added p99
  /// of both sets (the first pair included): each window's, their median, least and most.
  nlohmann::json flood_pairs_json(const nlohmann::json& point, std::size_t count) {
    std::vector<double> steady, flood, steady_cpu, flood_cpu;
    auto p99 = [](const nlohmann::json& w) {
      return w.contains("added") ? w["added"]["p99_us"].get<double>() : std::numeric_limits<double>::quiet_NaN();
    };
    auto cpu = [](const nlohmann::json& w) {
      return w.contains("relay_cpu_percent") ? w["relay_cpu_percent"].get<double>() : std::numeric_limits<double>::quiet_NaN();
    };
    auto take = [&](const nlohmann::json& s, const nlohmann::json& f) {
      steady.push_back(p99(s));
      flood.push_back(p99(f));
      steady_cpu.push_back(cpu(s));
      flood_cpu.push_back(cpu(f));
    };
    take(point["steady"], point["flood"]);
    for (std::size_t k = 1; k < options_.flood_pairs; ++k) {
      const nlohmann::json s = window_json(measured(false), count);
      take(s, window_json(measured(true), count));
    }
    auto summary = [](std::vector<double> v) {
      nlohmann::json each = v;
      std::erase_if(v, [](double x) { return std::isnan(x); });
      nlohmann::json j = {{"added_p99_us_each", each}, {"windows", v.size()}};
      if (v.empty()) return j;
      std::sort(v.begin(), v.end());
      const std::size_t n = v.size();
      j["added_p99_us_median"] = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
      j["added_p99_us_min"] = v.front();
      j["added_p99_us_max"] = v.back();
      return j;
    };
    nlohmann::json out = {{"pairs", options_.flood_pairs}, {"steady", summary(steady)}, {"flood", summary(flood)},
                          {"steady_relay_cpu_percent_each", steady_cpu}, {"flood_relay_cpu_percent_each", flood_cpu}};
    // Flood windows whose added p99 is above every steady window's: with no effect, the chance that
    // a given one is is 1/(steady windows + 1).
    const double steady_max = out["steady"].value("added_p99_us_max", std::numeric_limits<double>::infinity());
    out["flood_windows_above_every_steady"] = static_cast<std::size_t>(
        std::count_if(flood.begin(), flood.end(), [&](double x) { return !std::isnan(x) && x > steady_max; }));
    return out;
  }

  [[nodiscard]] std::size_t accepted_robots() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < active_; ++i) n += robots_[i].robot->state() == sim::EmulatedRobotState::accepted;
    return n;
  }
  void keep_logs() { processes_.keep_folder = true; }
  /// Stops the nodes (SIGTERM: each writes its report) and returns what their reports say of
  /// sessions, datagrams and the relay's own handling times.
  nlohmann::json finish() {
    nlohmann::json out = nlohmann::json::array();
    for (std::size_t n = 0; n < processes_.nodes.size(); ++n) {
      processes_.nodes[n]->terminate(5000ms);
      std::ifstream in(processes_.dir / ("node-" + std::to_string(n + 1) + ".json"));
      const auto report = nlohmann::json::parse(in, nullptr, false);
      if (!report.is_object()) {
        out.push_back({{"error", "no report"}});
        continue;
      }
      out.push_back({{"sessions", report.value("sessions", nlohmann::json())},
                     {"datagrams", report.value("datagrams", nlohmann::json())},
                     {"policer", report.value("policer", nlohmann::json())},
                     {"handling_us", report["relay"].value("handling_us", nlohmann::json())},
                     {"service_tick_us", report["relay"].value("service_tick_us", nlohmann::json())},
                     {"detect_offload", report.value("detect_offload", nlohmann::json())}});
    }
    return out;
  }
  [[nodiscard]] std::string folder() const { return processes_.dir.string(); }

 private:
  static udp::endpoint loopback(std::uint16_t port) {
    return udp::endpoint(transport::asio::ip::make_address("127.0.0.1"), port);
  }

  void add_robot(std::size_t i, std::int64_t now_us, std::size_t order) {
    RobotPeer& r = robots_[i];
    r.node = node_addresses_[i % nodes_];
    for (std::uint32_t n = 1; n <= nodes_; ++n) r.ring.add(n, protocol::PeerRole::server, r.key.key);
    sim::EmulatedRobotConfig config;
    config.robot_id = r.key.id;
    config.epoch = transport::wall_us();
    config.start_offset_us = static_cast<std::int64_t>(order % 1000) * 1000;  // hellos spread over 1 s
    if (is_streaming(i)) {
      config.frames = options_.frames;
      config.frame_rate_hz = kStreamHz;
    }
    r.open(io_, node_addresses_[i % nodes_], config, now_us, [this, &r, i](const protocol::Packet& p) {
      const auto* d = std::get_if<protocol::Drive>(&p.message);
      if (d == nullptr || i >= operators_.size() || !measuring_) return;
      const std::int64_t at = operators_[i].relay_sent_at[d->origin_seq % kSeqRing];
      if (at > 0) window_.relay_us.push_back(static_cast<double>(r.endpoint->receive_time_us() - at));
    });
    if (i < operators_.size()) r.endpoint->use_kernel_receive_time();
    if (is_streaming(i)) {
      bench::DetectionWatcher& w = watchers_[i - first_streaming()];
      for (std::uint32_t n = 1; n <= nodes_; ++n) w.ring.add(n, protocol::PeerRole::server, w.key.key);
      w.open(io_, r.node, r.key.id);
    }
  }

  /// The streaming robots: driven+1 .. driven+streaming (robot `driven` is the flood's).
  [[nodiscard]] std::size_t first_streaming() const { return options_.driven + 1; }
  [[nodiscard]] bool is_streaming(std::size_t i) const {
    return i >= first_streaming() && i - first_streaming() < watchers_.size();
  }
  /// Streaming robots among the active ones.
  [[nodiscard]] std::size_t streaming_robots() const {
    std::size_t n = 0;
    for (std::size_t i = 0; i < active_; ++i) n += is_streaming(i);
    return n;
  }

  /// The streams on: a second for their CameraInfo and the nodes' detectors to start, then a window
  /// like the steady one, with the streams' own figures and the comparison with `steady`.
  nlohmann::json streaming_json(const nlohmann::json& steady, std::size_t count) {
    const std::size_t n = streaming_robots();
    streaming_on_ = true;
    run(1000ms);
    std::vector<std::uint64_t> frames_before, detections_before;
    for (std::size_t k = 0; k < n; ++k) {
      frames_before.push_back(robots_[first_streaming() + k].robot->counters().frames_sent);
      detections_before.push_back(watchers_[k].detections);
    }
    const Window w = measured(false);
    run(300ms);  // the detections of the window's last frames
    streaming_on_ = false;
    std::uint64_t frames = 0, detections = 0;
    std::size_t served = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const std::uint64_t f = robots_[first_streaming() + k].robot->counters().frames_sent - frames_before[k];
      const std::uint64_t d = std::min(watchers_[k].detections - detections_before[k], f);
      frames += f;
      detections += d;
      served += f > 0 && static_cast<double>(d) >= 0.9 * static_cast<double>(f);
    }
    nlohmann::json j = window_json(w, count);
    j["streaming_robots"] = n;
    j["stream_hz"] = kStreamHz;
    j["frames_sent"] = frames;
    j["frames_per_s"] = static_cast<double>(frames) / w.wall_s;
    j["detections"] = detections;
    j["detections_per_s"] = static_cast<double>(detections) / w.wall_s;
    j["detected_fraction"] = frames > 0 ? static_cast<double>(detections) / static_cast<double>(frames) : 0.0;
    j["robots_served"] = served;
    double cpu = 0;
    for (double c : w.node_cpu_s) cpu += c;
    if (steady.contains("relay_cpu_percent") && j.contains("relay_cpu_percent")) {
      j["relay_cpu_us_per_streaming_robot_per_s"] =
          1e6 * (cpu / w.wall_s - steady["relay_cpu_percent"].get<double>() / 100) / static_cast<double>(n);
    }
    if (steady.contains("added") && j.contains("added")) {
      j["added_p99_us_minus_steady"] = j["added"]["p99_us"].get<double>() - steady["added"]["p99_us"].get<double>();
    }
    return j;
  }

  void add_operator(std::size_t k) {
    OperatorPeer& op = operators_[k];
    op.node = node_addresses_[(k + (options_.cross && nodes_ > 1 ? 1 : 0)) % nodes_];
    for (std::uint32_t n = 1; n <= nodes_; ++n) op.ring.add(n, protocol::PeerRole::server, op.key.key);
    op.endpoint = std::make_unique<transport::Endpoint>(
        io_, loopback(0), op.ring, op.key.id, [&op](const protocol::Packet& p, const udp::endpoint&) {
          if (const auto* ack = std::get_if<protocol::HelloAck>(&p.message)) op.accepted = ack->result == protocol::HelloResult::accepted;
          if (const auto* ping = std::get_if<protocol::Ping>(&p.message)) {
            op.endpoint->send(op.node, op.key.key, protocol::Pong{ping->ping_id, p.header.send_time_us, transport::now_us()});
          }
        });
  }

  /// Runs the robots, the operators and the network for `d`; with `flood`, robot `driven` also sends
  /// telemetry at flood_hz.
  void run(std::chrono::milliseconds d, bool flood = false) {
    const auto end = std::chrono::steady_clock::now() + d;
    const std::int64_t flood_period_us = flood ? static_cast<std::int64_t>(1e6 / options_.flood_hz) : 0;
    std::int64_t next_flood = transport::now_us();
    while (std::chrono::steady_clock::now() < end) {
      const std::int64_t t = transport::now_us();
      for (std::size_t i = 0; i < active_; ++i) {
        const RobotPeer::Sent sent = robots_[i].pump(t, streaming_on_ && is_streaming(i));
        if (measuring_ && sent.telemetry) ++window_.telemetry_sent;
        if (measuring_ && sent.frame) ++window_.frames_sent;
      }
      for (std::size_t k = 0; k < watchers_.size() && first_streaming() + k < active_; ++k) {
        if (robots_[first_streaming() + k].robot->state() == sim::EmulatedRobotState::accepted) watchers_[k].pump(t);
      }
      // Every flood datagram due since the last turn (the turn takes at least 0.5 ms: 10 kHz is 5 a
      // turn), at most 256 at once; a flood more than that behind starts again from now.
      for (int sent = 0; flood && t >= next_flood && sent < 256; ++sent) {
        next_flood += flood_period_us;
        RobotPeer& r = robots_[operators_.size()];
        protocol::Telemetry tel;
        tel.robot_time_us = t;
        r.endpoint->send(r.node, r.key.key, tel);
        ++window_.flood_sent;
      }
      if (flood && next_flood < t) next_flood = t + flood_period_us;
      if (t >= next_hello_us_) {
        next_hello_us_ = t + 500'000;
        for (OperatorPeer& op : operators_) {
          if (!op.accepted) {
            op.endpoint->send(op.node, op.key.key, protocol::Hello{protocol::PeerRole::operator_console, op.robot_id, "bench", 0});
          }
        }
      }
      if (t >= next_drive_us_) {
        if (measuring_ && next_drive_us_ > 0) window_.tick_late_us.push_back(static_cast<double>(t - next_drive_us_));
        next_drive_us_ = next_drive_us_ == 0 || t - next_drive_us_ > 20'000 ? t + 20'000 : next_drive_us_ + 20'000;
        drive_all();
      }
      io_.run_for(500us);
      io_.restart();
    }
  }

  void drive_all() {
    ++seq_;
    const bool relay_first = seq_ % 2 == 0;
    for (OperatorPeer& op : operators_) {
      for (int turn = 0; turn < 2; ++turn) {
        const bool relay = (turn == 0) == relay_first;
        const std::int64_t t = transport::now_us();
        (relay ? op.relay_sent_at : op.direct_sent_at)[seq_ % kSeqRing] = t;
        const protocol::Drive drive{protocol::CommandSource::teleop, true, 300, 0.1F, 0.0F, 0.0F, seq_, t};
        op.endpoint->send(relay ? op.node : baseline_->local_endpoint(), op.key.key, drive);
      }
      if (measuring_) ++window_.drives_sent;
    }
  }

  Window measured(bool flood) {
    window_ = Window{};
    std::uint64_t late_before = 0;
    for (std::size_t i = 0; i < active_; ++i) late_before += robots_[i].robot->counters().telemetry_late;
    std::vector<double> node_before, nats_before;
    for (auto& n : processes_.nodes) node_before.push_back(scenario::read_cpu_seconds(n->pid()).value_or(0));
    const std::vector<pid_t> nats = nats_pids();
    for (pid_t p : nats) nats_before.push_back(scenario::read_cpu_seconds(p).value_or(0));
    const double self_before = scenario::self_cpu_seconds();
    double detectors_before = 0;
    for (auto& d : processes_.detectors) detectors_before += scenario::read_cpu_seconds(d->pid()).value_or(0);
    const std::int64_t from = transport::now_us();
    measuring_ = true;
    run(std::chrono::milliseconds(static_cast<std::int64_t>(options_.seconds * 1000)), flood);
    measuring_ = false;
    window_.wall_s = 1e-6 * static_cast<double>(transport::now_us() - from);
    window_.self_cpu_s = scenario::self_cpu_seconds() - self_before;
    for (auto& d : processes_.detectors) window_.detectors_cpu_s += scenario::read_cpu_seconds(d->pid()).value_or(0);
    window_.detectors_cpu_s -= detectors_before;
    for (std::size_t n = 0; n < processes_.nodes.size(); ++n) {
      window_.node_cpu_s.push_back(scenario::read_cpu_seconds(processes_.nodes[n]->pid()).value_or(0) - node_before[n]);
    }
    for (std::size_t n = 0; n < nats.size(); ++n) window_.nats_cpu_s.push_back(scenario::read_cpu_seconds(nats[n]).value_or(0) - nats_before[n]);
    for (std::size_t i = 0; i < active_; ++i) window_.telemetry_late += robots_[i].robot->counters().telemetry_late;
    window_.telemetry_late -= late_before;
    return window_;
  }

  /// The NATS servers' pids: the children of this process that are not relay nodes.
  std::vector<pid_t> nats_pids() const {
    std::vector<pid_t> out;
    if (!processes_.cluster) return out;
    for (const auto& entry : fs::directory_iterator("/proc")) {
      const std::string name = entry.path().filename().string();
      if (name.empty() || !std::isdigit(static_cast<unsigned char>(name[0]))) continue;
      std::ifstream in(entry.path() / "stat");
      std::string text((std::istreambuf_iterator<char>(in)), {});
      const auto close = text.rfind(')');
      if (close == std::string::npos || text.find("(nats-server)") == std::string::npos) continue;
      std::stringstream fields(text.substr(close + 2));
      std::string state;
      pid_t parent = 0;
      fields >> state >> parent;
      if (parent == ::getpid()) out.push_back(static_cast<pid_t>(std::stol(name)));
    }
    return out;
  }

  nlohmann::json window_json(const Window& w, std::size_t robots) {
    nlohmann::json j;
    if (w.relay_us.empty() || w.direct_us.empty()) {
      j["error"] = "no drive arrived through the " + std::string(w.relay_us.empty() ? "relay" : "direct") + " path";
      return j;
    }
    const stats::Percentiles relay = stats::summarize(w.relay_us);
    const stats::Percentiles direct = stats::summarize(w.direct_us);
    const stats::Percentiles late = stats::summarize(w.tick_late_us);
    double node_cpu = 0, nats_cpu = 0, rss_delta = 0;
    for (double c : w.node_cpu_s) node_cpu += c;
    for (double c : w.nats_cpu_s) nats_cpu += c;
    nlohmann::json per_node = nlohmann::json::array();
    for (std::size_t n = 0; n < processes_.nodes.size(); ++n) {
      const double rss = rss_kib(processes_.nodes[n]->pid());
      rss_delta += rss - rss_before_kib_[n];
      per_node.push_back({{"cpu_percent", 100 * w.node_cpu_s[n] / w.wall_s}, {"rss_kib", rss},
                          {"rss_before_robots_kib", rss_before_kib_[n]}});
    }
    const double n_robots = static_cast<double>(robots);
    j = {{"window_s", w.wall_s},
         {"relay_one_way", percentiles_us(relay)},
         {"direct_one_way", percentiles_us(direct)},
         {"added",
          {{"median_us", relay.median - direct.median}, {"p99_us", relay.p99 - direct.p99}}},
         {"samples", {{"relay", w.relay_us.size()}, {"direct", w.direct_us.size()}, {"drives_sent", w.drives_sent}}},
         {"relay_cpu_percent", 100 * node_cpu / w.wall_s},
         {"relay_cpu_us_per_robot_per_s", 1e6 * node_cpu / w.wall_s / n_robots},
         {"relay_rss_kib_per_robot", rss_delta / n_robots},
         {"nats_cpu_percent", 100 * nats_cpu / w.wall_s},
         {"bench_cpu_percent", 100 * w.self_cpu_s / w.wall_s},
         {"bench_drive_tick_late", percentiles_us(late)},
         {"telemetry_sent", w.telemetry_sent},
         {"telemetry_late_ticks", w.telemetry_late},
         {"per_node", per_node}};
    if (w.flood_sent > 0) j["flood_telemetry_sent"] = w.flood_sent;
    if (!processes_.detectors.empty()) j["detectors_cpu_percent"] = 100 * w.detectors_cpu_s / w.wall_s;
    return j;
  }

  Options options_;
  std::size_t nodes_;
  std::string police_;
  Processes processes_;
  std::vector<udp::endpoint> node_addresses_;
  std::vector<double> rss_before_kib_;
  // After the processes and before the peers: the endpoints go first, while the io_context lives.
  transport::asio::io_context io_;
  std::vector<RobotPeer> robots_;
  std::vector<OperatorPeer> operators_;
  std::vector<bench::DetectionWatcher> watchers_;
  bool streaming_on_ = false;
  protocol::Keyring baseline_ring_;
  std::unique_ptr<transport::Endpoint> baseline_;
  std::size_t active_ = 0;
  bool measuring_ = false;
  Window window_;
  std::uint64_t seq_ = 0;
  std::int64_t next_hello_us_ = 0, next_drive_us_ = 0;
};

/// Per (nodes, robots) and police setting, over every round: the added p99 of the steady and the
/// flooded windows (each, median, least, most) and the nodes' CPU in them (each, median).
nlohmann::json police_comparison(const nlohmann::json& points) {
  std::map<std::string, std::map<std::string, std::array<std::vector<double>, 4>>> sets;  // steady, flood p99; cpus
  for (const nlohmann::json& point : points) {
    if (!point.contains("flood_pairs")) continue;
    const std::string at = std::to_string(point["nodes"].get<std::size_t>()) + " nodes, " +
                           std::to_string(point["robots"].get<std::size_t>()) + " robots";
    auto& set = sets[at][point["police"].get<std::string>()];
    const nlohmann::json& pairs = point["flood_pairs"];
    auto add = [](std::vector<double>& to, const nlohmann::json& from) {
      for (const auto& x : from) {
        if (x.is_number()) to.push_back(x.get<double>());
      }
    };
    add(set[0], pairs["steady"]["added_p99_us_each"]);
    add(set[1], pairs["flood"]["added_p99_us_each"]);
    add(set[2], pairs["steady_relay_cpu_percent_each"]);
    add(set[3], pairs["flood_relay_cpu_percent_each"]);
  }
  auto summary = [](std::vector<double> v) {
    nlohmann::json j = {{"each", v}};
    if (v.empty()) return j;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    j["median"] = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
    j["min"] = v.front();
    j["max"] = v.back();
    return j;
  };
  nlohmann::json out = nlohmann::json::object();
  for (const auto& [at, by_police] : sets) {
    for (const auto& [police, set] : by_police) {
      out[at][police] = {{"steady_added_p99_us", summary(set[0])},
                         {"flood_added_p99_us", summary(set[1])},
                         {"steady_relay_cpu_percent", summary(set[2])},
                         {"flood_relay_cpu_percent", summary(set[3])}};
    }
  }
  return out;
}

int fail(const std::string& why) {
  std::cout << nlohmann::json{{"bench", "fleet_scale"}, {"error", why}}.dump(2) << "\n";
  return 1;
}

}  // namespace

int main(int raw_argc, char** raw_argv) {
  Options options;
  // streaming=N and recording=PATH stand anywhere; the rest are positional.
  std::vector<char*> positional{raw_argv[0]};
  try {
    for (int a = 1; a < raw_argc; ++a) {
      const std::string arg = raw_argv[a];
      if (arg.rfind("streaming=", 0) == 0) {
        std::size_t used = 0;
        options.streaming = std::stoul(arg.substr(10), &used);
        if (used != arg.size() - 10) throw std::invalid_argument("streaming");
      } else if (arg.rfind("recording=", 0) == 0) {
        options.recording = arg.substr(10);
      } else if (arg.rfind("detectors=", 0) == 0) {
        std::size_t used = 0;
        options.detectors = std::stoul(arg.substr(10), &used);
        if (used != arg.size() - 10) throw std::invalid_argument("detectors");
      } else {
        positional.push_back(raw_argv[a]);
      }
    }
  } catch (const std::exception&) {
    std::cerr << "fogbot-bench-fleet-scale: streaming=N and detectors=K want numbers\n";
    return 2;
  }
  const int argc = static_cast<int>(positional.size());
  char** argv = positional.data();
  try {
    if (argc > 1) options.node_counts = parse_list(argv[1]);
    if (argc > 2) options.robot_counts = parse_list(argv[2]);
    if (argc > 3) options.driven = std::stoul(argv[3]);
    if (argc > 4) options.seconds = std::stod(argv[4]);
    if (argc > 5) options.cross = std::string(argv[5]) == "cross";
    if (argc > 6) {
      const std::string flood = argv[6];
      const auto x = flood.find('x');
      std::size_t used = 0;
      options.flood_hz = std::stod(flood.substr(0, x), &used);
      if (used != (x == std::string::npos ? flood.size() : x)) throw std::invalid_argument("flood");
      if (x != std::string::npos) {
        const std::string pairs = flood.substr(x + 1);
        options.flood_pairs = std::stoul(pairs, &used);
        if (used != pairs.size()) throw std::invalid_argument("flood");
      }
    }
    if (argc > 7) options.realtime = std::string(argv[7]) == "realtime";
    for (int a = 8; a < argc; ++a) {
      const std::string arg = argv[a];
      if (arg.starts_with("police=")) {
        const std::string value = arg.substr(7);
        if (value == "on" || value == "off") {
          options.police = {value};
        } else if (value == "both" || value.starts_with("bothx")) {
          std::size_t rounds = 1, used = 0;
          if (value != "both") {
            rounds = std::stoul(value.substr(5), &used);
            if (used != value.size() - 5 || rounds < 1 || rounds > 10) throw std::invalid_argument("police");
          }
          options.police.clear();
          for (std::size_t r = 0; r < rounds; ++r) options.police.insert(options.police.end(), {"off", "on"});
        } else {
          throw std::invalid_argument("police");
        }
      } else if (arg.starts_with("bin_dir=")) {
        options.bin_dir = arg.substr(8);
      } else if (a == 8) {
        options.bin_dir = arg;
      } else {
        throw std::invalid_argument(arg);
      }
    }
  } catch (const std::exception&) {
    std::cerr << "fogbot-bench-fleet-scale: bad argument (see the usage at the top of bench/fleet_scale.cpp)\n";
    return 2;
  }
  for (std::size_t n : options.node_counts) {
    if (n < 1 || n > 3) return std::cerr << "fogbot-bench-fleet-scale: nodes must be 1..3\n", 2;
  }
  for (std::size_t r : options.robot_counts) {
    if (r < 1 || r > 5000) return std::cerr << "fogbot-bench-fleet-scale: robots must be 1..5000\n", 2;
  }
  if (options.driven < 1 || options.driven > 200 || !(options.seconds >= 2 && options.seconds <= 600) ||
      options.flood_hz < 0 || options.flood_hz > 100'000 || options.flood_pairs < 1 || options.flood_pairs > 50) {
    std::cerr << "fogbot-bench-fleet-scale: driven 1..200, seconds 2..600, flood HZ 0..100000 with 1..50 pairs\n";
    return 2;
  }
  if (options.streaming > 200) return std::cerr << "fogbot-bench-fleet-scale: streaming must be 0..200\n", 2;
  if (options.detectors > 8) return std::cerr << "fogbot-bench-fleet-scale: detectors must be 0..8\n", 2;
  for (std::size_t n : options.node_counts) {
    if (options.detectors > 0 && n < 2) {
      return std::cerr << "fogbot-bench-fleet-scale: detectors= needs a cluster (2 or 3 nodes)\n", 2;
    }
  }
  if (options.streaming > 0) {
    try {
      options.frames = std::make_shared<const sim::FrameRecording>(sim::load_recording(options.recording));
    } catch (const std::invalid_argument& e) {
      std::cerr << "fogbot-bench-fleet-scale: " << e.what() << "\n";
      return 2;
    }
  }
  std::sort(options.robot_counts.begin(), options.robot_counts.end());
  // Every robot and operator holds a socket.
  rlimit files{};
  ::getrlimit(RLIMIT_NOFILE, &files);
  files.rlim_cur = files.rlim_max;
  ::setrlimit(RLIMIT_NOFILE, &files);

  nlohmann::json points = nlohmann::json::array();
  for (std::size_t nodes : options.node_counts) {
    for (const std::string& police : options.police) {
      FleetRun run(options, nodes, police);
      if (const std::string error = run.start(); !error.empty()) return fail(error);
      for (std::size_t count : options.robot_counts) {
        points.push_back(run.measure(count));
        std::cerr << "nodes " << nodes << " police " << police << " robots " << count << ": " << points.back().dump() << "\n";
      }
      // The nodes' own reports cover their whole run (every count of this fleet size).
      points.back()["node_reports"] = run.finish();
    }
  }
  std::cout << nlohmann::json{{"bench", "fleet_scale"},
                              {"seconds", options.seconds},
                              {"driven", options.driven},
                              {"path", options.cross ? "cross" : "local"},
                              {"flood_hz", options.flood_hz},
                              {"flood_pairs", options.flood_pairs},
                              {"net_priority", options.realtime ? "realtime" : "normal"},
                              {"streaming", options.streaming},
                              {"detectors", options.detectors},
                              {"police", options.police},
                              {"police_comparison", police_comparison(points)},
                              {"points", points}}
                   .dump(2)
            << "\n";
  return 0;
}
