// fogbot-server: the cloud relay and controller. Parses its flags, builds and validates the
// configuration, then runs a ServerNode on this thread until SIGINT or SIGTERM.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "common/cli.hpp"
#include "common/json_lines.hpp"
#include "protocol/transport/run_loop.hpp"
#include "server/server_node.hpp"

namespace {

using namespace fogbot;

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The flags as given, in their own units; build() turns them into a ServerConfig.
struct Flags {
  std::string listen = "127.0.0.1:47100", keys_dir, acl_path, report_path, trace_path;
  std::string worker_priority = "idle", net_priority = "normal";
  std::string cluster, cluster_prefix = "fogbot", detect_offload = "never", police = "on";
  double detect_deadline_ms = 250;
  int cluster_replicas = 0;  // 0: the number of --cluster servers, at most 3
  std::uint32_t server_id = 1, max_sessions = 1024, detector_threads = 1;
  double session_timeout_ms = 3000, ibvs_rate_hz = 5, decimate = 2, view_rate_hz = 5, target_size_px = 0, lambda = 0;
  bool no_view = false, no_predict = false, no_schedule = false, no_roi = false;
};

// A number flag must be finite: NaN passes every "below the bound" test and converts to nothing.
const CLI::Validator kFinite(
    [](std::string& text) {
      char* end = nullptr;
      const double value = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(value)) return "expects a finite number, got '" + text + "'";
      return std::string();
    },
    "");

void add_options(CLI::App& app, Flags& f) {
  // A flag given twice takes its last value, as scripts that append to a base command line expect.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--listen", f.listen, "UDP HOST:PORT for robots and operators");
  app.add_option("--keys", f.keys_dir, "directory of the *.key files of every robot and operator")->required();
  app.add_option("--acl", f.acl_path, "access list file: lines 'allow OPERATOR_ID ROBOT_ID' ('*' for any); none: all allowed");
  app.add_option("--server-id", f.server_id, "this server's sender id");
  app.add_option("--max-sessions", f.max_sessions, "registered robots and operators at most (1..100000)");
  app.add_option("--session-timeout-ms", f.session_timeout_ms, "a silent session expires after this long (>= 100)")->check(kFinite);
  app.add_option("--ibvs-rate-hz", f.ibvs_rate_hz, "the cloud controller's loop rate, 0.5..50 (the paper: 3 to 5 Hz)")->check(kFinite);
  app.add_option("--target-size-px", f.target_size_px, "the tag's size at the grasp spot for robots that do not send their camera (0: the simulated robot's; a robot's camera_info overrides it)")->check(kFinite);
  app.add_option("--lambda", f.lambda, "IBVS gain per second before scheduling (0: the default)")->check(kFinite);
  app.add_flag("--no-predict", f.no_predict, "disable delay compensation and target prediction (for comparison)");
  app.add_flag("--no-gain-schedule", f.no_schedule, "disable gain scheduling against the round trip (for comparison)");
  app.add_option("--decimate", f.decimate, "AprilTag quad decimation of the full-frame search")->check(kFinite);
  app.add_option("--detector-threads", f.detector_threads, "libapriltag threads per detection worker");
  app.add_flag("--no-roi", f.no_roi, "search every frame in full instead of around the tracked tag");
  app.add_option("--view-rate-hz", f.view_rate_hz, "camera view frames a second to operators, in (0, 30]")->check(kFinite);
  app.add_flag("--no-view", f.no_view, "send operators no camera view");
  app.add_option("--worker-priority", f.worker_priority,
                 "detection and camera-view threads: idle (SCHED_IDLE, spare CPU only, never delays the relay), "
                 "low (SCHED_BATCH at nice 19) or normal")
      ->check(CLI::IsMember({"idle", "low", "normal"}));
  app.add_option("--net-priority", f.net_priority,
                 "the network (relay) thread: normal, or realtime (SCHED_FIFO priority " +
                     std::to_string(server::vision::kNetRealtimePriority) +
                     " where root, CAP_SYS_NICE or RLIMIT_RTPRIO permit it; refused: logged, runs at normal)")
      ->check(CLI::IsMember({"normal", "realtime"}));
  app.add_option("--cluster", f.cluster,
                 "join a fleet of relay nodes on this NATS cluster with JetStream: nats://HOST:PORT[,nats://HOST:PORT...] "
                 "(docs/fleet.md); --server-id is this node's id and the key directory must hold its key of role server. "
                 "Without it: a single server");
  app.add_option("--detect-offload", f.detect_offload,
                 "with --cluster: hand camera frames to the fleet's fogbot-detector workers: never (default), auto (while "
                 "this node's detection does not keep up: its workers drop frames or its CPU is high) or always (while "
                 "workers answer); docs/fleet.md, \"Detection workers\"")
      ->check(CLI::IsMember({"never", "auto", "always"}));
  app.add_option("--detect-deadline-ms", f.detect_deadline_ms,
                 "an offloaded frame not answered within this is lost and the robot's next frame goes on, 1..10000")
      ->check(kFinite);
  app.add_option("--cluster-replicas", f.cluster_replicas,
                 "JetStream replicas of the fleet's buckets, 1..5 (default: the number of --cluster servers, at most 3)")
      ->check(CLI::Range(1, 5));
  app.add_option("--cluster-prefix", f.cluster_prefix,
                 "first part of the fleet's subject and bucket names (letters, digits, '_', '-'), so that fleets can "
                 "share a NATS cluster");
  app.add_option("--police", f.police,
                 "the ingress policer, per source address and port, before authentication: on (default), off, or "
                 "KEY=VALUE,... overriding the defaults: peers (max(4096, 2 x --max-sessions)), robot_hz (200), robot_burst "
                 "(100), operator_hz (1000), operator_burst (500), stranger_hz (100), stranger_burst (50), frames_hz "
                 "(12000), frames_burst (768), stop_hz (100), stop_burst (50), newcomer_hz (2000), newcomer_burst (1000), "
                 "min_idle_ms (2000); docs/fleet.md, \"Rate policing\"");
  app.add_option("--report", f.report_path, "write a JSON summary here at exit");
  app.add_option("--trace", f.trace_path, "write a JSON line here per detection and per controller step of a pickup");
}

/// The configuration the flags describe; throws std::invalid_argument (or the owner's refusal).
server::ServerConfig build(const Flags& f) {
  server::ServerConfig config;
  try {
    config.listen = transport::parse_endpoint(f.listen);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--listen: ") + e.what());
  }
  config.server_id = f.server_id;
  config.max_sessions = f.max_sessions;
  // Bounded before the conversion, which would overflow; the relay judges the value itself.
  if (std::abs(f.session_timeout_ms) > 1e12) throw std::invalid_argument("--session-timeout-ms is out of range");
  config.session_timeout_us = static_cast<std::int64_t>(f.session_timeout_ms * 1000);
  config.pickup.rate_hz = f.ibvs_rate_hz;
  if (f.target_size_px > 0) config.pickup.target_size_px = f.target_size_px;
  if (f.lambda > 0) config.pickup.lambda_per_s = f.lambda;
  config.pickup.predict = !f.no_predict;
  config.pickup.feed_forward = !f.no_predict;
  config.pickup.schedule_gain = !f.no_schedule;
  config.detector.quad_decimate = static_cast<float>(f.decimate);
  config.detector.threads = static_cast<int>(f.detector_threads);
  config.detector.use_roi = !f.no_roi;
  config.view = !f.no_view;
  config.view_rate_hz = f.view_rate_hz;
  config.worker_priority = *server::vision::parse_thread_priority(f.worker_priority);  // checked by the flag
  config.net_priority = *server::vision::parse_net_priority(f.net_priority);
  if (!f.cluster.empty()) {
    server::cluster::ClusterConfig cluster;
    cluster.servers = server::cluster::split_server_list(f.cluster);
    cluster.prefix = f.cluster_prefix;
    cluster.replicas = f.cluster_replicas > 0 ? f.cluster_replicas : static_cast<int>(std::min<std::size_t>(cluster.servers.size(), 3));
    config.cluster = cluster;
  }
  config.offload.mode = *server::detect::parse_offload_mode(f.detect_offload.c_str());  // checked by the flag
  if (std::abs(f.detect_deadline_ms) > 1e9) throw std::invalid_argument("--detect-deadline-ms is out of range");
  config.offload.deadline_us = static_cast<std::int64_t>(f.detect_deadline_ms * 1000);
  try {
    config.policer = server::parse_policer_config(f.police, config.policer);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--police: ") + e.what());
  }
  server::validate(config);
  return config;
}

}  // namespace

int main(int argc, char** argv) {
  cli::Program program("fogbot-server",
                       "The cloud relay: authenticates robots and operators (pre-shared keys), forwards operator\n"
                       "commands to the robot and telemetry, detections and a small camera view back; ingests the\n"
                       "robot camera stream, detects AprilTags on a worker thread, and runs the IBVS box pickup.");
  Flags flags;
  add_options(program.app, flags);
  if (const auto status = program.parse(argc, argv)) return *status;

  protocol::Keyring keys;
  server::AccessList acl;
  server::ServerConfig config;
  std::optional<JsonLinesFile> trace;
  try {
    config = build(flags);
    keys = protocol::Keyring::load_directory(flags.keys_dir);
    if (config.cluster && keys.role_of(flags.server_id) != protocol::PeerRole::server) {
      throw std::invalid_argument("--cluster: the key directory has no key of role server for --server-id " +
                                  std::to_string(flags.server_id) + " (fogbot-keygen --id " +
                                  std::to_string(flags.server_id) + " --role server)");
    }
    if (!flags.acl_path.empty()) acl = server::AccessList::parse(read_text(flags.acl_path), flags.acl_path);
    if (!flags.trace_path.empty()) config.trace = trace.emplace(flags.trace_path).sink();
  } catch (const std::exception& e) {
    return program.refuse(e);
  }
  try {
    transport::asio::io_context io;
    server::ServerNode node(io, config, keys, std::move(acl));
    node.apply_net_priority();  // this thread runs the io_context: it is the network thread
    transport::run_until_stopped(io, node);
    if (!flags.report_path.empty()) std::ofstream(flags.report_path) << node.report().dump(2) << "\n";
  } catch (const std::exception& e) {
    std::cerr << "fogbot-server: " << e.what() << "\n";
    return 1;
  }
  std::cerr << "fogbot-server: stopped\n";
  return 0;
}
