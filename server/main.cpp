// fogbot-server: the cloud relay and controller. Builds its parts from flags and runs an io_context.
#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>

#include "common/json_lines.hpp"

#include "protocol/flags.hpp"
#include "protocol/transport/run_loop.hpp"
#include "server/server_node.hpp"

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::invalid_argument("cannot read " + path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int run(int argc, char** argv) {
  using namespace fogbot;
  std::string listen = "127.0.0.1:47100", keys_dir, acl_path, report_path, trace_path, worker_priority = "idle",
              net_priority = "normal";
  std::uint32_t server_id = 1, max_sessions = 1024, detector_threads = 1;
  double session_timeout_ms = 3000, ibvs_rate_hz = 5, decimate = 2, view_rate_hz = 5, target_size_px = 0,
         lambda = 0;
  bool no_view = false, no_predict = false, no_schedule = false, no_roi = false;
  server::ServerConfig config;
  std::optional<JsonLinesFile> trace;
  protocol::Flags flags("fogbot-server",
                        "The cloud relay: authenticates robots and operators (pre-shared keys), forwards operator\n"
                        "commands to the robot and telemetry, detections and a small camera view back; ingests the\n"
                        "robot camera stream, detects AprilTags on a worker thread, and runs the IBVS box pickup.");
  flags.add("listen", &listen, "UDP HOST:PORT for robots and operators");
  flags.add("keys", &keys_dir, "directory of the *.key files of every robot and operator; required");
  flags.add("acl", &acl_path, "access list file: lines 'allow OPERATOR_ID ROBOT_ID' ('*' for any); none: all allowed");
  flags.add("server-id", &server_id, "this server's sender id");
  flags.add("max-sessions", &max_sessions, "registered robots and operators at most");
  flags.add("session-timeout-ms", &session_timeout_ms, "a silent session expires after this long");
  flags.add("ibvs-rate-hz", &ibvs_rate_hz, "the cloud controller's loop rate (the paper: 3 to 5 Hz)");
  flags.add("target-size-px", &target_size_px, "the tag's size at the grasp spot (0: the simulated robot's)");
  flags.add("lambda", &lambda, "IBVS gain per second before scheduling (0: the default)");
  flags.add("no-predict", &no_predict, "disable delay compensation and target prediction (for comparison)");
  flags.add("no-gain-schedule", &no_schedule, "disable gain scheduling against the round trip (for comparison)");
  flags.add("decimate", &decimate, "AprilTag quad decimation of the full-frame search");
  flags.add("detector-threads", &detector_threads, "libapriltag threads per detection worker");
  flags.add("no-roi", &no_roi, "search every frame in full instead of around the tracked tag");
  flags.add("view-rate-hz", &view_rate_hz, "camera view frames a second to operators");
  flags.add("no-view", &no_view, "send operators no camera view");
  flags.add("worker-priority", &worker_priority,
            "detection and camera-view threads: idle (SCHED_IDLE, spare CPU only, never delays the relay), "
            "low (SCHED_BATCH at nice 19) or normal");
  flags.add("net-priority", &net_priority,
            "the network (relay) thread: normal, or realtime (SCHED_FIFO priority " +
                std::to_string(server::vision::kNetRealtimePriority) +
                " where root, CAP_SYS_NICE or RLIMIT_RTPRIO permit it; refused: logged, runs at normal)");
  flags.add("report", &report_path, "write a JSON summary here at exit");
  flags.add("trace", &trace_path, "write a JSON line here per detection and per controller step of a pickup");
  const auto outcome = flags.parse(argc, argv, std::cout, std::cerr);
  if (outcome != protocol::Flags::Outcome::run) return protocol::Flags::exit_status(outcome);

  protocol::Keyring keys;
  server::AccessList acl;
  try {
    if (keys_dir.empty()) throw std::invalid_argument("--keys is required");
    config.listen = transport::parse_endpoint(listen);
    keys = protocol::Keyring::load_directory(keys_dir);
    if (!acl_path.empty()) acl = server::AccessList::parse(read_text(acl_path), acl_path);
    if (session_timeout_ms < 100) throw std::invalid_argument("--session-timeout-ms must be >= 100");
    if (ibvs_rate_hz < 0.5 || ibvs_rate_hz > 50) throw std::invalid_argument("--ibvs-rate-hz must be 0.5..50");
    if (view_rate_hz <= 0 || view_rate_hz > 30) throw std::invalid_argument("--view-rate-hz must be in (0, 30]");
    config.server_id = server_id;
    config.max_sessions = max_sessions;
    config.session_timeout_us = static_cast<std::int64_t>(session_timeout_ms * 1000);
    config.pickup.rate_hz = ibvs_rate_hz;
    if (target_size_px > 0) config.pickup.target_size_px = target_size_px;
    if (lambda > 0) config.pickup.lambda_per_s = lambda;
    config.pickup.predict = !no_predict;
    config.pickup.feed_forward = !no_predict;
    config.pickup.schedule_gain = !no_schedule;
    config.detector.quad_decimate = static_cast<float>(decimate);
    config.detector.threads = static_cast<int>(detector_threads);
    config.detector.use_roi = !no_roi;
    config.view = !no_view;
    config.view_rate_hz = view_rate_hz;
    const auto priority = server::vision::parse_thread_priority(worker_priority);
    if (!priority) throw std::invalid_argument("--worker-priority must be idle, low or normal");
    config.worker_priority = *priority;
    const auto net = server::vision::parse_net_priority(net_priority);
    if (!net) throw std::invalid_argument("--net-priority must be normal or realtime");
    config.net_priority = *net;
    server::validate(config);
    if (!trace_path.empty()) config.trace = trace.emplace(trace_path).sink();
  } catch (const std::exception& e) {
    std::cerr << "fogbot-server: " << e.what() << "\n";
    return 2;
  }
  transport::asio::io_context io;
  server::ServerNode node(io, config, keys, std::move(acl));
  node.apply_net_priority();  // this thread runs the io_context: it is the network thread
  transport::run_until_stopped(io, node);
  if (!report_path.empty()) std::ofstream(report_path) << node.report().dump(2) << "\n";
  std::cerr << "fogbot-server: stopped\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "fogbot-server: " << e.what() << "\n";
    return 1;
  }
}
