// fogbot-console: the operator console. Parses its flags, builds a ConsoleConfig (reading the key
// and the script, which is rejected with every error before anything is sent), and runs ConsoleApp.
#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>

#include "common/cli.hpp"
#include "common/cli_checks.hpp"
#include "console/console_app.hpp"
#include "console/list_app.hpp"
#include "protocol/transport/run_loop.hpp"

namespace {

using namespace fogbot;

/// The flags as typed, with their defaults.
struct Flags {
  std::string server = "127.0.0.1:47100", server_id = "1", bind = "127.0.0.1:0", key_path, script_path, record_path;
  std::string report_path, command_log_path, joystick_path;
  std::uint32_t robot_id = 0;
  bool headless = false, latched = false, mono = false, list = false;
  double rate = 1.0, ttl_ms = 500, duration_s = 0, start_timeout_s = 10, record_max_mb = 1024, send_hz = 50;
  double hold_first_ms = 600, hold_repeat_ms = 120, deadzone = 0.06, expo = 0.3, max_speed_mps = 0.45;
  bool observe = false, foxglove_teleop = false;
  std::string foxglove;
  double foxglove_teleop_hold_ms = 300;
};

// CLI11 reads "nan" and "inf" as numbers; no flag of the console means either.
const CLI::Validator kFinite(
    [](const std::string& text) -> std::string {
      double value = 0;
      if (!CLI::detail::lexical_cast(text, value) || !std::isfinite(value)) return "expects a finite number";
      return {};
    },
    "", "FINITE");

void add_flags(CLI::App& app, Flags& f) {
  app.add_option("--server", f.server,
                 "the relay node's HOST:PORT, or several, comma-separated: the console talks to one at a time "
                 "and moves to the next after a second of silence or a refusal (docs/fleet.md)");
  app.add_option("--bind", f.bind, "local HOST:PORT to send from (port 0: any)");
  app.add_option("--key", f.key_path, "this operator's key file (fogbot-keygen --role operator)")->required();
  app.add_option("--server-id", f.server_id,
                 "the relay node's sender id, or one per --server address, comma-separated in the same order")
      ->check(cli::parsed_by([](const std::string& ids) { transport::parse_relay_node_ids(ids); }, "ID[,ID...]"));
  app.add_option("--robot", f.robot_id, "the id of the robot to drive, 1..4294967295 (required unless --list)")
      ->check(CLI::Range(std::uint32_t{1}, std::numeric_limits<std::uint32_t>::max()));
  app.add_flag("--list", f.list,
               "print the fleet's robots (robot, node, state, round trip, last heard) and exit: 0 with the table, "
               "1 if no relay node answered");
  app.add_option("--script", f.script_path, "play this script (docs/console.md) instead of live driving");
  app.add_flag("--headless", f.headless, "no screen: progress on stderr, a JSON summary on stdout");
  app.add_option("--rate", f.rate, "script playback rate: divides drive and wait durations (0 < rate <= 100)")
      ->check(kFinite);
  app.add_option("--record", f.record_path, "record the session to this MCAP file (Foxglove opens it)");
  app.add_option("--record-max-mb", f.record_max_mb, "the recording stops taking messages at this size (MiB)")
      ->check(kFinite);
  app.add_option("--command-log", f.command_log_path, "write the operator's commands as a script here at exit");
  app.add_option("--joystick", f.joystick_path, "a joystick device (/dev/input/jsN) or a js_event replay file");
  app.add_option("--report", f.report_path, "write a JSON summary here at exit");
  app.add_option("--send-hz", f.send_hz,
                 "drive packets a second while a drive is held, 10..200: faster stops at the robot when "
                 "every stop copy is lost, for more bandwidth (docs/console.md)")
      ->check(kFinite);
  app.add_option("--ttl-ms", f.ttl_ms, "drive commands older than this at the edge are dropped, 1..60000")
      ->check(kFinite);
  app.add_option("--duration-s", f.duration_s, "exit after this long (0: until the script ends, q or a signal)")
      ->check(kFinite);
  app.add_option("--start-timeout-s", f.start_timeout_s, "a script fails if no session with telemetry by then")
      ->check(kFinite);
  app.add_flag("--latched", f.latched, "start in latched drive mode (a key press steps a velocity that stays)");
  app.add_option("--hold-first-ms", f.hold_first_ms, "a key counts as held this long after its first press")
      ->check(kFinite);
  app.add_option("--hold-repeat-ms", f.hold_repeat_ms, "and this long after an autorepeat")->check(kFinite);
  app.add_option("--deadzone", f.deadzone, "joystick axis deadzone, fraction of full scale")->check(kFinite);
  app.add_option("--expo", f.expo, "joystick expo: y = (1 - e) x + e x^3")->check(kFinite);
  app.add_option("--max-speed", f.max_speed_mps, "full-stick / full-key forward speed, m/s")->check(kFinite);
  app.add_flag("--mono", f.mono, "no colours");
}

void add_foxglove_flags(CLI::App& app, Flags& f) {
  app.add_flag("--observe", f.observe,
               "watch only: register as an operator of the robot and send no command at all (no drive, no stop)");
  app.add_option("--foxglove", f.foxglove,
                 "serve the live view to Foxglove (WebSocket) on HOST:PORT, e.g. 127.0.0.1:8765; it has no\n"
                 "authentication: bind 0.0.0.0 only on a trusted network (docs/foxglove.md)");
  app.add_flag("--foxglove-teleop", f.foxglove_teleop,
               "let Foxglove's Teleop panel drive (geometry_msgs/Twist), held like a key (needs --foxglove)");
  app.add_option("--foxglove-teleop-hold-ms", f.foxglove_teleop_hold_ms,
                 "a Teleop twist drives this long after it arrived, 50..1000")
      ->check(kFinite);
}

void apply_foxglove_flags(const Flags& f, console::ConsoleConfig& config) {
  config.observe = f.observe;
  if (f.foxglove.empty()) {
    if (f.foxglove_teleop) throw std::invalid_argument("--foxglove-teleop needs --foxglove HOST:PORT");
    return;
  }
  const auto at = transport::parse_endpoint(f.foxglove);
  console::FoxgloveOptions options;
  options.listen = boost::asio::ip::tcp::endpoint(at.address(), at.port());
  options.teleop = f.foxglove_teleop;
  if (!(f.foxglove_teleop_hold_ms >= 50 && f.foxglove_teleop_hold_ms <= 1000)) {
    throw std::invalid_argument("--foxglove-teleop-hold-ms must be 50..1000");
  }
  options.remote.hold_us = static_cast<std::int64_t>(f.foxglove_teleop_hold_ms * 1000);
  options.remote.max_linear_mps = f.max_speed_mps;
  config.foxglove = options;
}

/// Reads and parses a script. A bad one is reported on `err` as FILE:LINE:COLUMN: reason, every
/// error, and gives nullopt; an unreadable or oversized file throws std::invalid_argument.
std::optional<console::Script> read_script(const std::string& path, std::ostream& err) {
  std::ifstream file(path);
  if (!file) throw std::invalid_argument("cannot read the script " + path);
  std::stringstream text;
  text << file.rdbuf();
  if (text.str().size() > 1024 * 1024) throw std::invalid_argument("the script is over 1 MiB");
  auto parsed = console::parse_script(text.str());
  if (parsed.ok()) return std::move(*parsed.script);
  for (const auto& error : parsed.errors) {
    err << path << ":" << error.line << ":" << error.column << ": " << error.reason << "\n";
  }
  err << "fogbot-console: the script has " << parsed.errors.size() << " error(s); nothing was sent\n";
  return std::nullopt;
}

/// The configuration the flags describe (the script is read by the caller). Throws
/// std::invalid_argument naming the bad flag.
console::ConsoleConfig build_config(const Flags& f) {
  console::ConsoleConfig config;
  config.nodes = transport::parse_relay_nodes(f.server, f.server_id);
  config.bind = transport::parse_endpoint(f.bind);
  config.key = protocol::read_key_file(f.key_path);
  config.robot_id = f.robot_id;
  config.list = f.list;
  config.headless = f.headless;
  config.colour = !f.mono;
  config.record_path = f.record_path;
  config.record_max_mb = f.record_max_mb;
  config.command_log_path = f.command_log_path;
  config.joystick_path = f.joystick_path;
  config.script_run.player.rate = f.rate;
  config.sender = console::sender_config_at(f.send_hz);
  if (!(f.ttl_ms >= 1 && f.ttl_ms <= 60000)) throw std::invalid_argument("--ttl-ms must be 1..60000");
  config.ttl_ms = static_cast<std::uint16_t>(f.ttl_ms);
  config.duration_s = f.duration_s;
  if (!(f.start_timeout_s > 0)) throw std::invalid_argument("--start-timeout-s must be positive");
  config.script_run.start_timeout_us = static_cast<std::int64_t>(f.start_timeout_s * 1e6);
  config.keyboard.latched = f.latched;
  config.keyboard.hold.first_press_hold_us = static_cast<std::int64_t>(f.hold_first_ms * 1000);
  config.keyboard.hold.repeat_hold_us = static_cast<std::int64_t>(f.hold_repeat_ms * 1000);
  config.keyboard.max_linear_mps = f.max_speed_mps;
  config.joystick.deadzone = f.deadzone;
  config.joystick.expo = f.expo;
  config.joystick.max_linear_mps = f.max_speed_mps;
  return config;
}

int run(int argc, char** argv) {
  Flags flags;
  cli::Program program(
      "fogbot-console",
      "The operator console: keyboard or joystick teleoperation in a full-screen terminal interface,\n"
      "scripted command playback (docs/console.md) and the headless driver of CI runs. Sends the\n"
      "current command at --send-hz (50 by default); exit status 0 iff the script's expectations held\n"
      "(2: bad flag or bad script).");
  add_flags(program.app, flags);
  add_foxglove_flags(program.app, flags);
  if (const auto status = program.parse(argc, argv)) return *status;

  console::ConsoleConfig config;
  try {
    config = build_config(flags);
    apply_foxglove_flags(flags, config);
    if (!flags.script_path.empty()) {
      config.script = read_script(flags.script_path, std::cerr);
      if (!config.script) return cli::kBadUsage;  // rejected before anything is sent
    }
    config.validate();
  } catch (const std::exception& e) {
    return program.refuse(e);
  }

  transport::asio::io_context io;
  if (config.list) {
    console::ListApp list(io, config, std::cout, std::cerr);
    transport::run_until_stopped(io, list);
    return list.exit_status();
  }
  console::ConsoleApp app(io, std::move(config));
  transport::run_until_stopped(io, app);
  app.close();
  const auto report = app.report();
  if (!flags.report_path.empty()) std::ofstream(flags.report_path) << report.dump(2) << "\n";
  if (flags.headless) std::cout << report.dump() << "\n";
  std::cerr << "fogbot-console: stopped, expectations " << report["expectations"]["passed"] << " passed, "
            << report["expectations"]["failed"] << " failed\n";
  return app.exit_status();
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "fogbot-console: " << e.what() << "\n";
    return 1;
  }
}
