#pragma once
// The console program's wiring around its pure parts: the socket, the 50 Hz tick, the terminal and
// the joystick device, and dispatch. Each tick hands the inputs to the InputArbiter (who drives,
// what to push), plays the script (ScriptRun), sends what the one CommandSender gives, asks the
// SessionKeeper for hello and ping, and refreshes the view. Packets from the server update the
// robot status and the view (protocol_mapping), the link statistics and the camera (CameraFeed);
// what is received and sent goes to the SessionPublisher, which feeds the recording (RecordingFile)
// and, with --foxglove, the live Foxglove view (FoxgloveServer), whose Teleop twists (with
// --foxglove-teleop) go to the InputArbiter like keys; console_report() writes the summary.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "console/camera_feed.hpp"
#include "console/console_config.hpp"
#include "console/console_report.hpp"
#include "console/core/command_log.hpp"
#include "console/core/commands.hpp"
#include "console/core/input_arbiter.hpp"
#include "console/core/link_stats.hpp"
#include "console/core/script_run.hpp"
#include "console/core/view.hpp"
#include "console/foxglove/foxglove_server.hpp"
#include "console/joystick_source.hpp"
#include "console/protocol_mapping.hpp"
#include "console/recording_file.hpp"
#include "console/screen.hpp"
#include "console/session_publisher.hpp"
#include "protocol/keys.hpp"
#include "protocol/session_keeper.hpp"
#include "protocol/transport/endpoint.hpp"
#include "protocol/transport/fixed_tick.hpp"

namespace fogbot::console {

class ConsoleApp {
 public:
  /// Validates the configuration (std::invalid_argument); opens the socket, the screen (unless
  /// headless), the joystick and the recording (std::runtime_error when one cannot be opened).
  ConsoleApp(transport::asio::io_context& io, ConsoleConfig config);
  ~ConsoleApp();
  ConsoleApp(const ConsoleApp&) = delete;
  ConsoleApp& operator=(const ConsoleApp&) = delete;

  /// Sends a stop (unless the e-stop is latched) and stops after 4 ticks, so its copies go out.
  void shutdown();
  [[nodiscard]] bool stopped() const { return stopped_; }
  /// Gives the terminal back and closes the recording and the command log (also at destruction).
  void close();
  [[nodiscard]] nlohmann::json report() const;
  /// 0 when there is no script or every expectation held, 1 otherwise.
  [[nodiscard]] int exit_status() const;

 private:
  void on_packet(const protocol::Packet& packet);
  void on_hello_ack(const protocol::HelloAck& ack);
  void on_robot_event(const protocol::Event& event);
  void tick(std::int64_t now_us);
  void read_inputs(std::int64_t now_us);
  void run_script(std::int64_t now_us);
  void send_commands(std::int64_t now_us);
  void keep_session(std::int64_t now_us);
  void update_link_view(std::int64_t now_us);
  void draw(std::int64_t now_us);
  void begin_shutdown(std::int64_t now_us);
  void push_action(const PlayerAction& action, std::int64_t now_us);
  void event(const std::string& text);
  void send(const protocol::Message& message);
  void start_foxglove(transport::asio::io_context& io);
  static std::int64_t now() { return transport::now_us(); }

  ConsoleConfig config_;
  protocol::Keyring keys_;
  std::unique_ptr<transport::Endpoint> endpoint_;
  std::unique_ptr<Screen> screen_;
  std::unique_ptr<JoystickSource> joystick_source_;
  InputArbiter arbiter_;
  std::optional<ScriptRun> script_;
  CommandSender sender_;
  CommandEncoder encoder_;
  protocol::SessionKeeper session_;
  LinkStats link_;
  CameraFeed camera_;
  CommandLogWriter command_log_;
  RecordingFile recording_;
  std::unique_ptr<FoxgloveServer> foxglove_;
  SessionPublisher publisher_;
  ConsoleView view_;

  std::int64_t start_us_;
  std::int64_t stop_at_us_ = 0;
  std::int64_t next_draw_us_ = 0;
  bool stopped_ = false;
  LinkHealth last_health_ = LinkHealth::unknown;
  std::uint64_t telemetry_received_ = 0;
  CommandCounts commands_sent_;
  std::uint64_t send_failures_ = 0;
  std::optional<transport::FixedTick> tick_;  // last: it calls into everything above
};

}  // namespace fogbot::console
