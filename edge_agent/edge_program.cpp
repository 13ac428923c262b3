#include "edge_agent/edge_program.hpp"

#include <algorithm>
#include <fstream>
#include <iostream>
#include <stdexcept>

#include "common/cli_checks.hpp"
#include "protocol/transport/run_loop.hpp"

namespace fogbot::edge {
namespace {

// Runs `make`, naming `flag` in what it throws.
template <typename Make>
auto for_flag(const char* flag, Make make) {
  try {
    return make();
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string(flag) + ": " + e.what());
  }
}

protocol::KeyFile read_key(const char* flag, const std::string& path, protocol::PeerRole role) {
  protocol::KeyFile key = for_flag(flag, [&] { return protocol::read_key_file(path); });
  if (key.role != role) {
    throw std::invalid_argument(std::string(flag) + ": " + path + " is not a " + protocol::to_string(role) + " key");
  }
  return key;
}

// A number of at least `min`, for the flags that have no upper bound.
CLI::Validator at_least(double min) {
  return CLI::Validator(
      [min](std::string& text) -> std::string {
        double value = 0;
        if (!CLI::detail::lexical_cast(text, value)) return "'" + text + "' is not a number";
        if (!(value >= min)) return "must be at least " + CLI::detail::to_string(min) + ", not " + text;
        return {};
      },
      "NUMBER >= " + CLI::detail::to_string(min));
}

}  // namespace

void add_edge_options(CLI::App& app, EdgeOptions& o) {
  // A flag given twice takes its last value, so that a wrapper can append to a command line.
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.add_option("--server", o.server,
                 "the relay node's HOST:PORT, or several, comma-separated: the edge obeys one at a time and "
                 "moves to the next after a link time-out or a refusal (docs/fleet.md)");
  app.add_option("--bind", o.bind, "local HOST:PORT to send from (port 0: any)");
  app.add_option("--key", o.key_path, "this robot's key file (fogbot-keygen --role robot)")->required();
  app.add_option("--server-id", o.server_id,
                 "the relay node's sender id, or one per --server address, comma-separated in the same order")
      ->check(cli::parsed_by([](const std::string& ids) { transport::parse_relay_node_ids(ids); }, "ID[,ID...]"));
  app.add_option("--balancer", o.balancer,
                 "sim (in-process simulation), udp (external low-level controller over UDP) or serial (a "
                 "microcontroller on a UART or USB serial line, or fogbot-serial-emulator)")
      ->check(CLI::IsMember({"sim", "udp", "serial"}));
  app.add_option("--scene", o.scene,
                 "with --balancer sim: static, turned (the tag out of view at the start), anywhere (0.6 to 5 m "
                 "from the tag, any heading), two_boxes (a second, fixed box nearer), carrier or empty");
  app.add_option("--seed", o.seed, "with --balancer sim: scene variation seed (0: the nominal scene)");
  app.add_option("--balance-law", o.balance_law,
                 "with --balancer sim: the simulated robot's balance law, cascade or state_feedback (docs/sim.md, "
                 "step 5; default " + std::string(sim::to_string(sim::BalanceConfig{}.law)) + ")")
      ->check(cli::parsed_by([](const std::string& law) { sim::parse_balance_law(law); }, "cascade|state_feedback"));
  app.add_option("--lowlevel", o.lowlevel, "with --balancer udp: the low-level controller's HOST:PORT");
  app.add_option("--lowlevel-key", o.lowlevel_key_path,
                 "with --balancer udp (required there): the link's key file (fogbot-keygen --role low-level)");
  app.add_option("--device", o.device, "with --balancer serial (required there): the serial device, e.g. /dev/ttyACM0");
  app.add_option("--baud", o.baud, "with --balancer serial: the line's rate, 230400 to 4000000 (default 921600)");
  app.add_option("--flow", o.flow, "with --balancer serial: none (default) or rtscts (hardware flow control)")
      ->check(CLI::IsMember({"none", "rtscts"}));
  app.add_option("--liveness", o.liveness, "adaptive (window follows measured inter-arrival times) or fixed (the paper's)")
      ->check(CLI::IsMember({"adaptive", "fixed"}));
  app.add_option("--window-ms", o.window_ms, "the fixed mode's sliding window")->check(CLI::Range(10.0, 5000.0));
  app.add_option("--link-timeout-ms", o.link_timeout_ms,
                 "silence from the server after which the link counts as lost (pings go out at least twice "
                 "per time-out)")
      ->check(at_least(50));
  app.add_option("--duration-s", o.duration_s, "exit after this long (0: run until SIGINT/SIGTERM)")
      ->check(at_least(0));
  app.add_option("--fec", o.fec,
                 "on (default): Reed-Solomon parity on camera frames, as much as the loss the server reports "
                 "needs; off: none")
      ->check(CLI::IsMember({"on", "off"}));
  app.add_option("--video-pacing-headroom", o.video_pacing_headroom,
                 "with --video-rate adaptive: pace at this multiple of the rate while the server reports no "
                 "sign of a queue and the stream uses under 0.65 of its rate (default 3; 1: at the rate; "
                 "docs/camera.md)")
      ->check(CLI::Range(1.0, 8.0));
  app.add_option("--video-start", o.video_start,
                 "with --video-rate adaptive: paced (default): at the start rate (1 Mbit/s) from the first "
                 "frame; unpaced: every fragment at once until the server's first report of a sign of a queue "
                 "(as fresh as off where the link has room; a capped link queues for its first second; "
                 "docs/camera.md)")
      ->check(CLI::IsMember({"unpaced", "paced"}));
  app.add_option("--video-rate", o.video_rate,
                 "off (default): every fragment of a frame sent at once; adaptive: camera fragments are paced at "
                 "the rate the server's reports allow, and the JPEG quality follows it (for a capped link; "
                 "docs/camera.md has why it is not the default); a number: paced at that many kbit/s")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            if (text == "adaptive" || text == "off") return {};
            double kbps = 0;
            if (!CLI::detail::lexical_cast(text, kbps) || !(kbps >= 16 && kbps <= 1e6)) {
              return "adaptive, off, or kbit/s in 16..1000000, not '" + text + "'";
            }
            return {};
          },
          "adaptive|off|KBPS"));
  add_camera_options(app, o.camera);
  app.add_option("--report", o.report_path, "write a JSON summary here at exit");
  app.add_option("--trace", o.trace_path,
                 "write a JSON line every 100 ms here: set-point, source, link, simulation truth");
}

EdgeProgramConfig build_edge_config(const EdgeOptions& o) {
  EdgeProgramConfig config;
  EdgeNodeConfig& node = config.node;
  node.nodes = transport::parse_relay_nodes(o.server, o.server_id);  // names the flag at fault
  node.bind = for_flag("--bind", [&] { return transport::parse_endpoint(o.bind); });
  node.key = read_key("--key", o.key_path, protocol::PeerRole::robot);
  node.core.mode = o.liveness == "fixed" ? LivenessMode::fixed : LivenessMode::adaptive;
  node.core.fixed_window_us = static_cast<std::int64_t>(o.window_ms * 1000);
  node.core.validate();
  node.session.silence_us = static_cast<std::int64_t>(o.link_timeout_ms * 1000);
  // On an idle link the pongs are all the server sends: one lost pong must not look like silence.
  node.session.ping_period_us = std::min<std::int64_t>(node.session.ping_period_us, node.session.silence_us / 2);
  node.session.validate();
  node.duration_s = o.duration_s;
  node.fec = o.fec == "on";
  if (o.balancer == "udp") {
    if (o.lowlevel_key_path.empty()) throw std::invalid_argument("--balancer udp needs --lowlevel-key");
    UdpBalancerConfig udp;
    udp.peer = for_flag("--lowlevel", [&] { return transport::parse_endpoint(o.lowlevel); });
    udp.key = read_key("--lowlevel-key", o.lowlevel_key_path, protocol::PeerRole::low_level);
    config.balancer = udp;
  } else if (o.balancer == "serial") {
    SerialBalancerConfig serial;
    serial.device.path = o.device;
    serial.device.baud = o.baud;
    serial.device.flow = o.flow == "rtscts" ? FlowControl::rtscts : FlowControl::none;
    serial.device.validate();
    config.balancer = serial;
  } else {
    SimBalancerConfig sim;
    sim.scene = for_flag("--scene", [&] { return sim::make_scene(o.scene, o.seed); });
    if (!o.balance_law.empty()) {
      sim.scene.controller.law = for_flag("--balance-law", [&] { return sim::parse_balance_law(o.balance_law); });
    }
    sim.limits = SpeedLimits{node.core.linear.max_abs, node.core.yaw.max_abs};
    config.balancer = sim;
  }
  EdgeCameraSetup camera = build_camera_setup(o.camera, std::get_if<SimBalancerConfig>(&config.balancer));
  VideoRateConfig& video = node.video;
  video.control.pacing_headroom = o.video_pacing_headroom;
  video.control.unpaced_start = o.video_start == "unpaced";
  if (o.video_rate == "adaptive") {
    video.mode = VideoRateMode::adaptive;
  } else if (o.video_rate == "off") {
    video.mode = VideoRateMode::off;
  } else {
    video.mode = VideoRateMode::fixed;
    video.fixed_kbps = std::stod(o.video_rate);  // checked by the flag's validator
  }
  if (const auto* sim = std::get_if<SimBalancerConfig>(&config.balancer); sim != nullptr && o.camera.source.empty()) {
    video.quality.max_quality = sim->jpeg_quality;
    video.frame_rate_hz = sim->scene.camera_rate_hz;
  } else {
    video.quality.max_quality = o.camera.jpeg_quality;
    video.frame_rate_hz = o.camera.rate_hz > 0 ? o.camera.rate_hz : 15.0;
  }
  video.quality.min_quality = std::min(video.quality.min_quality, video.quality.max_quality);
  video.validate();
  node.camera_info = camera.camera;
  config.camera = camera.capture;
  config.report_path = o.report_path;
  if (!o.trace_path.empty()) {
    config.trace_file = for_flag("--trace", [&] { return std::make_shared<JsonLinesFile>(o.trace_path); });
    node.trace = config.trace_file->sink();
  }
  return config;
}

EdgeProgram::EdgeProgram(EdgeProgramConfig config) : config_(std::move(config)) {
  if (const auto* sim = std::get_if<SimBalancerConfig>(&config_.balancer)) {
    balancer_ = std::make_unique<SimBalancer>(*sim);
  } else if (const auto* udp = std::get_if<UdpBalancerConfig>(&config_.balancer)) {
    balancer_ = std::make_unique<UdpBalancer>(io_, *udp);
  } else {
    balancer_ = std::make_unique<SerialBalancer>(io_, std::get<SerialBalancerConfig>(config_.balancer));
  }
  if (config_.camera) {
    camera_ = std::make_unique<CameraCapture>(*config_.camera, &transport::now_us);  // a missing device: refused
    check_frame_size(config_.node.camera_info->model, camera_->width_px(), camera_->height_px());
  }
  try {
    node_ = std::make_unique<EdgeNode>(io_, config_.node, *balancer_, camera_.get());
  } catch (const boost::system::system_error& e) {
    throw std::invalid_argument("--bind " + transport::to_string(config_.node.bind) + ": " + e.what());
  }
}

EdgeProgram::~EdgeProgram() = default;

int EdgeProgram::run() {
  transport::run_until_stopped(io_, *node_);
  if (!config_.report_path.empty()) std::ofstream(config_.report_path) << node_->report().dump(2) << "\n";
  std::cerr << "fogbot-edge: stopped\n";
  return 0;
}

}  // namespace fogbot::edge
