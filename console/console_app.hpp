#pragma once
// The console program's wiring: one 50 Hz tick reads the inputs (keys, joystick, script), sends
// through the single CommandSender path, pings the server, and refreshes the view, the recording
// and the command log. Packets from the server update the robot status, the link statistics, the
// pickup view and the camera.
#include <cstdint>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "console/core/command_log.hpp"
#include "console/core/commands.hpp"
#include "console/core/joystick.hpp"
#include "console/core/keyboard.hpp"
#include "console/core/link_stats.hpp"
#include "console/core/recording.hpp"
#include "console/core/script.hpp"
#include "console/core/view.hpp"
#include "console/joystick_source.hpp"
#include "console/protocol_mapping.hpp"
#include "console/screen.hpp"
#include "protocol/clock_sync.hpp"
#include "protocol/frame_assembly.hpp"
#include "protocol/keys.hpp"
#include "protocol/transport/endpoint.hpp"

namespace fogbot::console {

/// Pings go out at 5 Hz, so the loss window of 100 ping ids spans the last 20 s.
inline LinkStatsConfig default_link_config() {
  LinkStatsConfig config;
  config.sequence_window = 100;
  return config;
}

struct ConsoleConfig {
  transport::udp::endpoint server;
  transport::udp::endpoint bind;
  std::string server_text;
  protocol::KeyFile key;
  std::uint32_t server_id = 1;
  std::uint32_t robot_id = 0;
  std::optional<Script> script;
  PlayerConfig player;
  bool headless = false;
  bool colour = true;
  std::string record_path;
  std::string command_log_path;
  std::string joystick_path;
  KeyboardConfig keyboard;
  JoystickConfig joystick;
  SenderConfig sender;
  LinkStatsConfig link = default_link_config();
  std::int64_t ping_period_us = 200'000;
  std::int64_t hello_period_us = 1'000'000;
  std::int64_t draw_period_us = 50'000;
  std::int64_t start_timeout_us = 10'000'000;  // a script waits this long for the session
  std::uint16_t ttl_ms = 500;
  double duration_s = 0;  // 0: until the script ends, q, or a signal
  double record_max_mb = 1024;  // the recording stops taking messages at this size
  void validate() const;
};

class ConsoleApp {
 public:
  ConsoleApp(transport::asio::io_context& io, ConsoleConfig config);
  ~ConsoleApp();

  void shutdown();
  [[nodiscard]] bool stopped() const { return stopped_; }
  /// Gives the terminal back and closes the recording and the command log (also at destruction).
  void close();
  [[nodiscard]] nlohmann::json report() const;
  /// 0 when there is no script or every expectation held, 1 otherwise.
  [[nodiscard]] int exit_status() const;

 private:
  void on_packet(const protocol::Packet& packet);
  void on_frame(const protocol::FrameFragment& fragment, std::int64_t now);
  void schedule_tick();
  void tick();
  void read_inputs(std::int64_t now);
  void run_script(std::int64_t now);
  void send_commands(std::int64_t now);
  void draw(std::int64_t now);
  void push_action(const PlayerAction& action, std::int64_t now);
  void event(const std::string& text);
  void send(const protocol::Message& message);
  std::int64_t now() const { return transport::now_us(); }

  ConsoleConfig config_;
  transport::asio::steady_timer timer_;
  protocol::Keyring keys_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  std::unique_ptr<Screen> screen_;
  std::unique_ptr<JoystickSource> joystick_source_;
  std::optional<JoystickMapper> joystick_;
  KeyboardDriver keyboard_;
  CommandSender sender_;
  CommandEncoder encoder_;
  LinkStats link_;
  protocol::ClockSync clock_;
  protocol::FrameAssembler frames_;
  std::optional<ScriptPlayer> player_;
  CommandLogWriter command_log_;
  std::ofstream record_file_;
  std::unique_ptr<SessionRecorder> recorder_;

  ConsoleView view_;
  cv::Mat camera_;  // the last decoded frame, grey
  std::int64_t camera_time_us_ = 0;
  protocol::Detections detections_;
  std::int64_t detections_time_us_ = 0;

  bool stopped_ = false;
  bool stopping_ = false;
  std::int64_t stop_at_us_ = 0;
  bool quit_requested_ = false;
  std::int64_t start_us_ = 0;
  std::int64_t next_tick_us_ = 0;
  std::int64_t next_ping_us_ = 0;
  std::int64_t next_hello_us_ = 0;
  std::int64_t next_draw_us_ = 0;
  std::int64_t last_rx_us_ = 0;
  std::optional<DriveSetpoint> script_drive_;
  std::uint64_t recorded_messages_ = 0;
  std::uint64_t recording_dropped_ = 0;
  bool script_started_ = false;
  bool script_failed_to_start_ = false;
  std::uint32_t ping_id_ = 0;
  LinkHealth last_health_ = LinkHealth::unknown;
  std::uint64_t frames_decoded_ = 0;
  std::uint64_t frames_undecodable_ = 0;
  std::uint64_t telemetry_received_ = 0;
  std::uint64_t commands_by_kind_[7] = {};
  std::uint64_t send_failures_ = 0;
};

}  // namespace fogbot::console
