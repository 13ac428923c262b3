#pragma once
// Everything fogbot-console runs with, built by main from its flags and validated once here.
#include <cstdint>
#include <optional>
#include <string>

#include "console/core/commands.hpp"
#include "console/core/joystick.hpp"
#include "console/core/keyboard.hpp"
#include "console/core/link_stats.hpp"
#include "console/core/remote_teleop.hpp"
#include "console/core/script.hpp"
#include "console/core/script_run.hpp"
#include "protocol/keys.hpp"
#include "protocol/session_keeper.hpp"
#include "protocol/transport/endpoint.hpp"

namespace fogbot::console {

/// Pings go out at 5 Hz, so the loss window of 100 ping ids spans the last 20 s.
inline LinkStatsConfig default_link_config() {
  LinkStatsConfig config;
  config.sequence_window = 100;
  return config;
}

/// Hello every second until the server accepts, ping at 5 Hz, and a second without a datagram
/// counts the session gone (a restarted server knows nothing of us and answers nothing).
inline protocol::SessionKeeperConfig default_session_config() {
  protocol::SessionKeeperConfig config;
  config.hello_period_us = 1'000'000;
  config.ping_period_us = 200'000;
  config.silence_us = 1'000'000;
  return config;
}

/// The live Foxglove view (--foxglove and its companions).
struct FoxgloveOptions {
  boost::asio::ip::tcp::endpoint listen;  // 127.0.0.1 unless asked otherwise: it has no authentication
  bool teleop = false;                    // --foxglove-teleop: the Teleop panel may drive
  RemoteTeleopConfig remote;              // the twist's hold time and limits
};

struct ConsoleConfig {
  transport::udp::endpoint server;
  transport::udp::endpoint bind;
  std::string server_text;
  protocol::KeyFile key;
  std::uint32_t server_id = 1;
  std::uint32_t robot_id = 0;
  std::optional<Script> script;
  ScriptRunConfig script_run;  // the player's rate and the start timeout
  bool headless = false;
  bool colour = true;
  std::string record_path;
  std::string command_log_path;
  std::string joystick_path;
  KeyboardConfig keyboard;
  JoystickConfig joystick;
  SenderConfig sender;  // its tick_us is the console's tick (50 Hz)
  LinkStatsConfig link = default_link_config();
  protocol::SessionKeeperConfig session = default_session_config();
  std::int64_t draw_period_us = 50'000;
  std::uint16_t ttl_ms = 500;
  double duration_s = 0;        // 0: until the script ends, q, or a signal
  double record_max_mb = 1024;  // the recording stops taking messages at this size
  bool observe = false;         // --observe: watch only; no command of any kind is sent
  std::optional<FoxgloveOptions> foxglove;  // --foxglove HOST:PORT
  /// Throws std::invalid_argument naming the bad field or flag.
  void validate() const;
};

}  // namespace fogbot::console
