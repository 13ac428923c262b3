// fogbot-console: the operator console. Builds its parts from flags and runs an io_context.
#include <fstream>
#include <iostream>
#include <sstream>

#include "console/console_app.hpp"
#include "protocol/transport/run_loop.hpp"
#include "protocol/flags.hpp"

namespace {

int run(int argc, char** argv) {
  using namespace fogbot;
  std::string server = "127.0.0.1:47100", bind = "127.0.0.1:0", key_path, script_path, record_path;
  std::string report_path, command_log_path, joystick_path;
  std::uint32_t robot_id = 0, server_id = 1;
  bool headless = false, latched = false, mono = false;
  double rate = 1.0, ttl_ms = 500, duration_s = 0, start_timeout_s = 10, record_max_mb = 1024;
  double hold_first_ms = 600, hold_repeat_ms = 120, deadzone = 0.06, expo = 0.3, max_speed_mps = 0.45;
  protocol::Flags flags(
      "fogbot-console",
      "The operator console: keyboard or joystick teleoperation in a full-screen terminal interface,\n"
      "scripted command playback (docs/console.md) and the headless driver of CI runs. Sends the\n"
      "current command at 50 Hz; exit status 0 iff the script's expectations held (2: bad flag or\n"
      "bad script).");
  flags.add("server", &server, "the server's HOST:PORT");
  flags.add("bind", &bind, "local HOST:PORT to send from (port 0: any)");
  flags.add("key", &key_path, "this operator's key file (fogbot-keygen --role operator); required");
  flags.add("server-id", &server_id, "the server's sender id");
  flags.add("robot", &robot_id, "the id of the robot to drive; required");
  flags.add("script", &script_path, "play this script (docs/console.md) instead of live driving");
  flags.add("headless", &headless, "no screen: progress on stderr, a JSON summary on stdout");
  flags.add("rate", &rate, "script playback rate: divides drive and wait durations (0 < rate <= 100)");
  flags.add("record", &record_path, "record the session to this MCAP file (Foxglove opens it)");
  flags.add("record-max-mb", &record_max_mb, "the recording stops taking messages at this size (MiB)");
  flags.add("command-log", &command_log_path, "write the operator's commands as a script here at exit");
  flags.add("joystick", &joystick_path, "a joystick device (/dev/input/jsN) or a js_event replay file");
  flags.add("report", &report_path, "write a JSON summary here at exit");
  flags.add("ttl-ms", &ttl_ms, "drive commands older than this at the edge are dropped");
  flags.add("duration-s", &duration_s, "exit after this long (0: until the script ends, q or a signal)");
  flags.add("start-timeout-s", &start_timeout_s, "a script fails if no session with telemetry by then");
  flags.add("latched", &latched, "start in latched drive mode (a key press steps a velocity that stays)");
  flags.add("hold-first-ms", &hold_first_ms, "a key counts as held this long after its first press");
  flags.add("hold-repeat-ms", &hold_repeat_ms, "and this long after an autorepeat");
  flags.add("deadzone", &deadzone, "joystick axis deadzone, fraction of full scale");
  flags.add("expo", &expo, "joystick expo: y = (1 - e) x + e x^3");
  flags.add("max-speed", &max_speed_mps, "full-stick / full-key forward speed, m/s");
  flags.add("mono", &mono, "no colours");
  const auto outcome = flags.parse(argc, argv, std::cout, std::cerr);
  if (outcome != protocol::Flags::Outcome::run) return protocol::Flags::exit_status(outcome);

  console::ConsoleConfig config;
  try {
    if (key_path.empty()) throw std::invalid_argument("--key is required");
    config.server = transport::parse_endpoint(server);
    config.bind = transport::parse_endpoint(bind);
    config.server_text = server;
    config.key = protocol::read_key_file(key_path);
    config.server_id = server_id;
    config.robot_id = robot_id;
    config.headless = headless;
    config.colour = !mono;
    config.record_path = record_path;
    config.record_max_mb = record_max_mb;
    config.command_log_path = command_log_path;
    config.joystick_path = joystick_path;
    config.player.rate = rate;
    if (!(ttl_ms >= 1 && ttl_ms <= 60000)) throw std::invalid_argument("--ttl-ms must be 1..60000");
    config.ttl_ms = static_cast<std::uint16_t>(ttl_ms);
    config.duration_s = duration_s;
    if (!(start_timeout_s > 0)) throw std::invalid_argument("--start-timeout-s must be positive");
    config.start_timeout_us = static_cast<std::int64_t>(start_timeout_s * 1e6);
    config.keyboard.latched = latched;
    config.keyboard.hold.first_press_hold_us = static_cast<std::int64_t>(hold_first_ms * 1000);
    config.keyboard.hold.repeat_hold_us = static_cast<std::int64_t>(hold_repeat_ms * 1000);
    config.keyboard.max_linear_mps = max_speed_mps;
    config.joystick.deadzone = deadzone;
    config.joystick.expo = expo;
    config.joystick.max_linear_mps = max_speed_mps;
    if (!script_path.empty()) {
      std::ifstream file(script_path);
      if (!file) throw std::invalid_argument("cannot read the script " + script_path);
      std::stringstream text;
      text << file.rdbuf();
      if (text.str().size() > 1024 * 1024) throw std::invalid_argument("the script is over 1 MiB");
      auto parsed = console::parse_script(text.str());
      if (!parsed.ok()) {
        // Rejected before anything is sent.
        for (const auto& error : parsed.errors) {
          std::cerr << script_path << ":" << error.line << ":" << error.column << ": " << error.reason
                    << "\n";
        }
        std::cerr << "fogbot-console: the script has " << parsed.errors.size()
                  << " error(s); nothing was sent\n";
        return 2;
      }
      config.script = std::move(*parsed.script);
    }
    config.validate();
  } catch (const std::exception& e) {
    std::cerr << "fogbot-console: " << e.what() << "\n";
    return 2;
  }

  transport::asio::io_context io;
  console::ConsoleApp app(io, std::move(config));
  transport::run_until_stopped(io, app);
  app.close();
  const auto report = app.report();
  if (!report_path.empty()) std::ofstream(report_path) << report.dump(2) << "\n";
  if (headless) std::cout << report.dump() << "\n";
  std::cerr << "fogbot-console: stopped, expectations " << report["expectations"]["passed"]
            << " passed, " << report["expectations"]["failed"] << " failed\n";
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
