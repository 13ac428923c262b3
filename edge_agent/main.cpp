// fogbot-edge: the robot's command unit. Builds its parts from flags and runs an io_context.
#include <fstream>
#include <iostream>
#include <optional>

#include "common/json_lines.hpp"

#include "edge_agent/edge_node.hpp"
#include "edge_agent/sim_balancer.hpp"
#include "edge_agent/udp_balancer.hpp"
#include "protocol/flags.hpp"
#include "protocol/transport/run_loop.hpp"

namespace {

int run(int argc, char** argv) {
  using namespace fogbot;
  std::string server = "127.0.0.1:47100", bind = "127.0.0.1:0", key_path, balancer_kind = "sim", scene = "static";
  std::string lowlevel = "127.0.0.1:47300", lowlevel_key, liveness = "adaptive", report_path, trace_path;
  std::int64_t seed = 0;
  std::uint32_t server_id = 1;
  double window_ms = 250, duration_s = 0, link_timeout_ms = 1000;
  protocol::Flags flags("fogbot-edge",
                        "The robot's command unit: receives commands from fogbot-server, applies liveness (heartbeat),\n"
                        "explicit stops, e-stop, ramps and the command mux, and drives the balancer at 200 Hz: the\n"
                        "simulated robot in-process (--balancer sim) or a low-level controller over UDP (--balancer udp).\n"
                        "Streams camera frames and telemetry to the server.");
  flags.add("server", &server, "the server's HOST:PORT");
  flags.add("bind", &bind, "local HOST:PORT to send from (port 0: any)");
  flags.add("key", &key_path, "this robot's key file (fogbot-keygen --role robot); required");
  flags.add("server-id", &server_id, "the server's sender id");
  flags.add("balancer", &balancer_kind, "sim (in-process simulation) or udp (external low-level controller)");
  flags.add("scene", &scene, "with --balancer sim: static, carrier or empty");
  flags.add("seed", &seed, "with --balancer sim: scene variation seed (0: the nominal scene)");
  flags.add("lowlevel", &lowlevel, "with --balancer udp: the low-level controller's HOST:PORT");
  flags.add("lowlevel-key", &lowlevel_key, "with --balancer udp: the link's key file (--role low-level)");
  flags.add("liveness", &liveness, "adaptive (window follows measured inter-arrival times) or fixed (the paper's)");
  flags.add("window-ms", &window_ms, "the fixed mode's sliding window");
  flags.add("link-timeout-ms", &link_timeout_ms, "silence from the server after which the link counts as lost");
  flags.add("duration-s", &duration_s, "exit after this long (0: run until SIGINT/SIGTERM)");
  flags.add("report", &report_path, "write a JSON summary here at exit");
  flags.add("trace", &trace_path, "write a JSON line every 100 ms here: set-point, source, link, simulation truth");
  const auto outcome = flags.parse(argc, argv, std::cout, std::cerr);
  if (outcome != protocol::Flags::Outcome::run) return protocol::Flags::exit_status(outcome);

  edge::EdgeNodeConfig config;
  std::optional<JsonLinesFile> trace;
  try {
    if (key_path.empty()) throw std::invalid_argument("--key is required");
    config.server = transport::parse_endpoint(server);
    config.bind = transport::parse_endpoint(bind);
    config.key = protocol::read_key_file(key_path);
    if (config.key.role != protocol::PeerRole::robot) throw std::invalid_argument(key_path + " is not a robot key");
    config.server_id = server_id;
    if (liveness == "adaptive") config.core.mode = edge::LivenessMode::adaptive;
    else if (liveness == "fixed") config.core.mode = edge::LivenessMode::fixed;
    else throw std::invalid_argument("--liveness must be adaptive or fixed");
    if (window_ms < 10 || window_ms > 5000) throw std::invalid_argument("--window-ms must be 10..5000");
    config.core.fixed_window_us = static_cast<std::int64_t>(window_ms * 1000);
    if (link_timeout_ms < 50) throw std::invalid_argument("--link-timeout-ms must be >= 50");
    config.link_timeout_us = static_cast<std::int64_t>(link_timeout_ms * 1000);
    if (duration_s < 0) throw std::invalid_argument("--duration-s must be >= 0");
    config.duration_s = duration_s;
    config.core.validate();
    if (!trace_path.empty()) config.trace = trace.emplace(trace_path).sink();
  } catch (const std::exception& e) {
    std::cerr << "fogbot-edge: " << e.what() << "\n";
    return 2;
  }

  transport::asio::io_context io;
  std::unique_ptr<edge::Balancer> balancer;
  if (balancer_kind == "sim") {
    edge::SimBalancerConfig sim_config;
    sim_config.scene = sim::make_scene(scene, static_cast<std::uint64_t>(seed));
    balancer = std::make_unique<edge::SimBalancer>(sim_config);
  } else if (balancer_kind == "udp") {
    if (lowlevel_key.empty()) throw std::invalid_argument("--balancer udp needs --lowlevel-key");
    edge::UdpBalancerConfig udp_config;
    udp_config.peer = transport::parse_endpoint(lowlevel);
    udp_config.key = protocol::read_key_file(lowlevel_key);
    balancer = std::make_unique<edge::UdpBalancer>(io, udp_config);
  } else {
    std::cerr << "fogbot-edge: --balancer must be sim or udp\n";
    return 2;
  }
  edge::EdgeNode node(io, config, *balancer);
  transport::run_until_stopped(io, node);
  if (!report_path.empty()) {
    std::ofstream(report_path) << node.report().dump(2) << "\n";
  }
  std::cerr << "fogbot-edge: stopped\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "fogbot-edge: " << e.what() << "\n";
    return 1;
  }
}
