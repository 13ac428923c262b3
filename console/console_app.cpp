#include "console/console_app.hpp"

#include <opencv2/imgcodecs.hpp>

#include <chrono>
#include <iostream>
#include <stdexcept>

namespace fogbot::console {
namespace {

std::uint64_t wall_ns() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

nlohmann::json telemetry_json(const protocol::Telemetry& t) {
  return {{"robot_time_us", t.robot_time_us}, {"liveness", protocol::to_string(t.liveness_state)},
          {"estopped", t.estopped},           {"fell", t.fell},
          {"pickup_active", t.pickup_active}, {"box_grasped", t.box_grasped},
          {"linear_mps", t.linear_mps},       {"yaw_rate_radps", t.yaw_rate_radps},
          {"height_m", t.height_m},           {"lean_rad", t.lean_rad},
          {"window_ms", t.teleop.window_ms},  {"rejected", t.rejected}};
}

nlohmann::json detections_json(const protocol::Detections& d) {
  nlohmann::json tags = nlohmann::json::array();
  for (std::size_t i = 0; i < d.count && i < d.tags.size(); ++i) {
    const auto& tag = d.tags[i];
    tags.push_back({{"id", tag.id},
                    {"corners_px", tag.corners_px},
                    {"centre_x_px", tag.centre_x_px},
                    {"centre_y_px", tag.centre_y_px},
                    {"size_px", tag.size_px}});
  }
  return {{"frame_id", d.frame_id}, {"width_px", d.width_px}, {"height_px", d.height_px},
          {"detect_ms", d.detect_ms}, {"tags", tags}};
}

}  // namespace

void ConsoleConfig::validate() const {
  if (key.role != protocol::PeerRole::operator_console) {
    throw std::invalid_argument("the key file is not an operator key (fogbot-keygen --role operator)");
  }
  if (robot_id == 0) throw std::invalid_argument("--robot ID is required");
  if (ttl_ms == 0) throw std::invalid_argument("--ttl-ms must be positive");
  if (ping_period_us <= 0 || hello_period_us <= 0 || draw_period_us <= 0) {
    throw std::invalid_argument("periods must be positive");
  }
  if (duration_s < 0) throw std::invalid_argument("--duration-s must be >= 0");
  if (!(record_max_mb > 0)) throw std::invalid_argument("--record-max-mb must be positive");
  if (headless && !script && duration_s == 0) {
    throw std::invalid_argument("--headless needs --script or --duration-s");
  }
  player.validate();
  keyboard.validate();
  joystick.validate();
  sender.validate();
  link.validate();
}

ConsoleApp::ConsoleApp(transport::asio::io_context& io, ConsoleConfig config)
    : config_(std::move(config)),
      timer_(io),
      keyboard_(config_.keyboard),
      sender_(config_.sender),
      encoder_(transport::wall_us(), config_.ttl_ms),
      link_(config_.link),
      frames_(protocol::AssemblerConfig{}) {
  config_.validate();
  keys_.add(config_.server_id, protocol::PeerRole::server, config_.key.key);
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config_.bind, keys_, config_.key.id,
      [this](const protocol::Packet& p, const transport::udp::endpoint&) { on_packet(p); },
      [this](protocol::Reject, const transport::udp::endpoint&) { ++view_.link.local_rejects; });
  if (!config_.joystick_path.empty()) {
    joystick_source_ = std::make_unique<JoystickSource>(config_.joystick_path);
    joystick_.emplace(config_.joystick);
  }
  if (config_.script) player_.emplace(*config_.script, config_.player);
  if (!config_.record_path.empty()) {
    record_file_.open(config_.record_path, std::ios::binary | std::ios::trunc);
    if (!record_file_) throw std::runtime_error("cannot write " + config_.record_path);
    recorder_ = std::make_unique<SessionRecorder>(
        record_file_, "fogbot-console",
        static_cast<std::uint64_t>(config_.record_max_mb * 1024.0 * 1024.0));
  }
  view_.link.server = config_.server_text;
  view_.robot.input = player_ ? "script" : joystick_ ? "joystick" : "keyboard";
  if (!config_.headless) screen_ = std::make_unique<Screen>(config_.colour);
  start_us_ = now();
  next_tick_us_ = start_us_;
  next_draw_us_ = start_us_;
  std::cerr << "fogbot-console: operator " << config_.key.id << " for robot " << config_.robot_id
            << " via " << config_.server_text << " from "
            << transport::to_string(endpoint_->local_endpoint()) << "\n";
  schedule_tick();
}

ConsoleApp::~ConsoleApp() { close(); }

void ConsoleApp::event(const std::string& text) {
  view_.add_event(text);
  // With the screen up, stderr would scribble over it; the event list shows the line instead.
  if (!screen_) std::cerr << "fogbot-console: " << text << "\n";
  if (recorder_) recorder_->record(RecordChannel::event, wall_ns(), {{"code", "console"}, {"text", text}});
}

void ConsoleApp::shutdown() {
  if (stopping_) return;
  // Send a stop on the way out, and let the copies drain for a few ticks.
  sender_.set_drive(std::nullopt);
  if (!sender_.estop_latched()) sender_.push(CommandKind::stop);
  stopping_ = true;
  stop_at_us_ = now() + 4 * config_.sender.tick_us;
}

void ConsoleApp::close() {
  screen_.reset();  // give the terminal back before anything else prints
  if (recorder_) {
    recorded_messages_ = recorder_->messages();
    recording_dropped_ = recorder_->dropped();
    recorder_->finish();
    record_file_.close();
    recorder_.reset();
  }
  if (!config_.command_log_path.empty()) {
    std::ofstream log(config_.command_log_path, std::ios::trunc);
    log << command_log_.finish(now());
    config_.command_log_path.clear();
  }
}

void ConsoleApp::send(const protocol::Message& message) {
  if (!endpoint_->send(config_.server, config_.key.key, message)) ++send_failures_;
}

namespace {
constexpr std::int64_t kSessionSilenceUs = 1'000'000;
}  // namespace

void ConsoleApp::on_packet(const protocol::Packet& packet) {
  const std::int64_t t = now();
  last_rx_us_ = t;
  // The server's header sequence is shared by everything it sends to every peer, so its gaps are
  // not our loss; loss is measured on our own ping ids as their pongs return (round trip).
  link_.on_datagram(t);
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, protocol::HelloAck>) {
          const bool up = m.result == protocol::HelloResult::accepted;
          if (up != view_.link.session_up) {
            event(up ? "session up: the server accepted us"
                     : "the server refused the session (result " +
                           std::to_string(static_cast<int>(m.result)) + ")");
          }
          view_.link.session_up = up;
        } else if constexpr (std::is_same_v<M, protocol::Telemetry>) {
          ++telemetry_received_;
          apply_telemetry(m, view_.robot.status, view_.link);
          if (recorder_) recorder_->record(RecordChannel::telemetry, wall_ns(), telemetry_json(m));
        } else if constexpr (std::is_same_v<M, protocol::PickupStatus>) {
          apply_pickup_status(m, view_.robot.status, view_.pickup);
          if (view_.pickup.active) sender_.acknowledge(CommandKind::pickup_start);  // it runs
          if (recorder_) {
            recorder_->record(RecordChannel::pickup, wall_ns(),
                              {{"phase", protocol::to_string(m.phase)}, {"tag_id", m.tag_id},
                               {"size_px", m.size_px}, {"target_size_px", m.target_size_px},
                               {"error_x_px", m.error_x_px}, {"error_y_px", m.error_y_px},
                               {"elapsed_s", m.elapsed_s}, {"reason", m.reason}});
          }
        } else if constexpr (std::is_same_v<M, protocol::Detections>) {
          detections_ = m;
          detections_time_us_ = t;
          if (recorder_) recorder_->record(RecordChannel::detections, wall_ns(), detections_json(m));
        } else if constexpr (std::is_same_v<M, protocol::FrameFragment>) {
          on_frame(m, t);
        } else if constexpr (std::is_same_v<M, protocol::Event>) {
          if (m.code == protocol::EventCode::pickup_started) sender_.acknowledge(CommandKind::pickup_start);
          const std::string line = apply_event(m, view_.robot.status);
          if (recorder_) {
            recorder_->record(RecordChannel::event, wall_ns(),
                              {{"code", event_name(m.code)}, {"text", m.text}});
          }
          view_.add_event(line);
          if (!screen_) std::cerr << "fogbot-console: robot: " << line << "\n";
        } else if constexpr (std::is_same_v<M, protocol::Ping>) {
          send(protocol::Pong{m.ping_id, packet.header.send_time_us, t});
        } else if constexpr (std::is_same_v<M, protocol::Pong>) {
          if (clock_.add(m.ping_send_time_us, m.ping_recv_time_us, packet.header.send_time_us, t)) {
            link_.on_rtt(clock_.last_rtt_us());
          }
          link_.on_sequence(m.ping_id, t);
        }
      },
      packet.message);
}

void ConsoleApp::on_frame(const protocol::FrameFragment& fragment, std::int64_t t) {
  if (frames_.add(fragment, t) != protocol::FrameAssembler::Result::complete) return;
  const auto frame = frames_.frame();
  if (recorder_) recorder_->record_jpeg(wall_ns(), frame.bytes);
  if (!screen_) return;  // headless: no need to decode
  const cv::Mat encoded(1, static_cast<int>(frame.bytes.size()), CV_8UC1,
                        const_cast<std::uint8_t*>(frame.bytes.data()));
  cv::Mat grey = cv::imdecode(encoded, cv::IMREAD_GRAYSCALE);
  if (grey.empty()) {
    ++frames_undecodable_;
    return;
  }
  ++frames_decoded_;
  camera_ = grey;
  camera_time_us_ = t;
}

void ConsoleApp::schedule_tick() {
  if (stopped_) return;
  const std::int64_t wait = std::max<std::int64_t>(0, next_tick_us_ - now());
  timer_.expires_after(std::chrono::microseconds(wait));
  timer_.async_wait([this](boost::system::error_code ec) {
    if (ec || stopped_) return;
    tick();
    schedule_tick();
  });
}

void ConsoleApp::push_action(const PlayerAction& action, std::int64_t t) {
  sender_.push(action.kind, action.arm, action.tag_id);
  command_log_.on_action(t, action.kind, action.arm, action.tag_id);
  // The operator's own pickup actions set the outcome at once; the server's phases (or a lost
  // cancel's still-running phases) correct it as they arrive.
  if (action.kind == CommandKind::pickup_start) view_.robot.status.pickup = PickupOutcome::running;
  if (action.kind == CommandKind::pickup_cancel &&
      view_.robot.status.pickup == PickupOutcome::running) {
    view_.robot.status.pickup = PickupOutcome::cancelled;
  }
  switch (action.kind) {
    case CommandKind::stop: event("stop sent"); break;
    case CommandKind::estop: event("E-STOP latched (sending)"); break;
    case CommandKind::estop_release: event("e-stop release sent"); break;
    case CommandKind::arm: event(std::string("arm ") + to_string(action.arm)); break;
    case CommandKind::pickup_start: event("pickup start sent"); break;
    case CommandKind::pickup_cancel: event("pickup cancel sent"); break;
    case CommandKind::drive: break;
  }
}

void ConsoleApp::read_inputs(std::int64_t t) {
  if (screen_) {
    for (const int code : screen_->read_keys()) {
      const KeyResult result = keyboard_.on_key(code, t);
      if (result.toggle_help) view_.show_help = !view_.show_help;
      if (result.command) push_action(*result.command, t);
      if (result.quit) {
        quit_requested_ = true;
        event("quit");
      }
    }
  }
  if (joystick_source_) {
    for (const auto& e : joystick_source_->poll(t)) {
      if (auto action = joystick_->on_event(e)) push_action(*action, t);
    }
  }
}

void ConsoleApp::run_script(std::int64_t t) {
  script_drive_.reset();
  if (!player_ || player_->state() != PlayerState::running) return;
  if (!script_started_) {
    // Start once the session is up and the robot has reported, so timings mean something.
    if (view_.link.session_up && view_.robot.status.telemetry_seen) {
      script_started_ = true;
      event("script started");
    } else if (t - start_us_ > config_.start_timeout_us) {
      script_failed_to_start_ = true;
      event("script not started: no session with telemetry within the start timeout");
      shutdown();
      return;
    } else {
      return;
    }
  }
  const PlayerTick out = player_->tick(t, view_.robot.status);
  for (const auto& line : out.progress) event(line);
  for (const auto& action : out.actions) push_action(action, t);
  view_.script = "script line " + std::to_string(player_->current_line()) + "  " +
                 std::to_string(player_->passed()) + " passed " +
                 std::to_string(player_->failed()) + " failed";
  if (player_->state() != PlayerState::running) shutdown();
  // The script's drive goes through the same sender as a held key.
  script_drive_ = out.drive;
}

void ConsoleApp::send_commands(std::int64_t t) {
  std::optional<DriveSetpoint> drive;
  if (player_) {
    drive = script_drive_;
  } else if (joystick_ && joystick_->deadman_held()) {
    drive = joystick_->drive();
  } else {
    drive = keyboard_.drive(t);
  }
  if (stopping_) drive.reset();
  sender_.set_drive(drive);
  command_log_.on_drive(t, drive);
  view_.robot.driving = drive.has_value() && !sender_.estop_latched();
  view_.robot.sent = drive.value_or(DriveSetpoint{});
  for (const Command& command : sender_.tick()) {
    send(encoder_.encode(command, t));
    ++commands_by_kind_[static_cast<int>(command.kind)];
    if (recorder_) recorder_->record_command(wall_ns(), command);
  }
  view_.robot.estop_latched = sender_.estop_latched();
}

void ConsoleApp::draw(std::int64_t t) {
  view_.link.stats = link_.snapshot(t);
  if (view_.link.stats.health != last_health_) {
    if (view_.link.stats.health == LinkHealth::lost) event("LINK LOST: nothing from the server");
    if (view_.link.stats.health == LinkHealth::degraded) event(link_warning(view_.link.stats));
    if (view_.link.stats.health == LinkHealth::good && last_health_ != LinkHealth::unknown) {
      event("link good again");
    }
    last_health_ = view_.link.stats.health;
  }
  view_.robot.status.link_up = view_.link.stats.health == LinkHealth::good ||
                               view_.link.stats.health == LinkHealth::degraded;
  view_.robot.speed_scale = keyboard_.speed_scale();
  view_.robot.latched_mode = keyboard_.latched();
  if (!screen_ || t < next_draw_us_) return;
  next_draw_us_ = t + config_.draw_period_us;
  const auto [cols, rows] = screen_->camera_cells();
  if (!camera_.empty() && cols > 0) {
    ImageOverlay overlay;
    overlay.centre_line = true;
    overlay.target_centre_x_px = (camera_.cols - 1) / 2.0;
    overlay.target_centre_y_px = (camera_.rows - 1) / 2.0;
    overlay.target_size_px = view_.pickup.target_size_px;
    if (detections_.count > 0 && t - detections_time_us_ < 500'000) {
      std::array<PointPx, 4> corners{};
      for (std::size_t i = 0; i < 4; ++i) {
        corners[i] = {detections_.tags[0].corners_px[2 * i], detections_.tags[0].corners_px[2 * i + 1]};
      }
      overlay.tag_corners_px = corners;
    }
    GrayImageView image{camera_.cols, camera_.rows,
                        std::span<const std::uint8_t>(camera_.data, camera_.total())};
    view_.camera = render_half_blocks(image, cols, rows, overlay);
    view_.camera_age_s = static_cast<double>(t - camera_time_us_) * 1e-6;
  }
  screen_->draw(view_);
}

void ConsoleApp::tick() {
  const std::int64_t t = now();
  next_tick_us_ += config_.sender.tick_us;
  if (t - next_tick_us_ > 10 * config_.sender.tick_us) next_tick_us_ = t + config_.sender.tick_us;

  if (!stopping_) {
    read_inputs(t);
    if (quit_requested_) shutdown();
    run_script(t);
    if (config_.duration_s > 0 && static_cast<double>(t - start_us_) * 1e-6 >= config_.duration_s) {
      event("duration reached");
      shutdown();
    }
  }
  send_commands(t);
  if (t >= next_ping_us_) {
    next_ping_us_ = t + config_.ping_period_us;
    send(protocol::Ping{++ping_id_});
  }
  // A server that restarted knows nothing of us and answers nothing, pings included: after a second
  // of silence the session counts as gone and the hello starts again.
  if (view_.link.session_up && t - last_rx_us_ > kSessionSilenceUs) {
    view_.link.session_up = false;
    event("link lost: no datagram from the server for 1 s; registering again");
  }
  if (!view_.link.session_up && t >= next_hello_us_) {
    next_hello_us_ = t + config_.hello_period_us;
    send(protocol::Hello{protocol::PeerRole::operator_console, config_.robot_id,
                         "console-" + std::to_string(config_.key.id)});
  }
  draw(t);
  if (stopping_ && t >= stop_at_us_) {
    stopped_ = true;
    timer_.cancel();
    endpoint_->close();
  }
}

int ConsoleApp::exit_status() const {
  if (!player_) return 0;
  if (script_failed_to_start_) return 1;
  return player_->succeeded() ? 0 : 1;
}

nlohmann::json ConsoleApp::report() const {
  const LinkSnapshot s = link_.snapshot(now());
  nlohmann::json rejects = nlohmann::json::object();
  const auto& counts = endpoint_->receiver().rejects();
  for (std::size_t i = 1; i < counts.size(); ++i) {
    if (counts[i] > 0) rejects[protocol::to_string(static_cast<protocol::Reject>(i))] = counts[i];
  }
  nlohmann::json commands = nlohmann::json::object();
  for (int i = 0; i < 7; ++i) {
    commands[to_string(static_cast<CommandKind>(i))] = commands_by_kind_[i];
  }
  nlohmann::json results = nlohmann::json::array();
  int passed = 0, failed = 0;
  std::string script_state = "none";
  if (player_) {
    for (const auto& r : player_->results()) {
      results.push_back({{"line", r.line}, {"text", r.text}, {"passed", r.passed},
                         {"at_s", static_cast<double>(r.at_us) * 1e-6}, {"reason", r.reason}});
    }
    passed = player_->passed();
    failed = player_->failed() + (script_failed_to_start_ ? 1 : 0);
    script_state = script_failed_to_start_ ? "not_started"
                   : player_->state() == PlayerState::finished ? "finished"
                   : player_->state() == PlayerState::aborted  ? "aborted"
                                                               : "interrupted";
    // A script cut short (signal, q) has not held its expectations.
    if (player_->state() == PlayerState::running && !script_failed_to_start_) ++failed;
  }
  return {
      {"expectations", {{"passed", passed}, {"failed", failed}, {"results", results}}},
      {"script", {{"state", script_state}, {"line", player_ ? player_->current_line() : 0}}},
      {"link",
       {{"rtt_median_ms", s.rtt_median_ms}, {"rtt_p99_ms", s.rtt_p99_ms},
        {"rtt_samples", s.rtt_samples}, {"jitter_ms", s.jitter_ms}, {"loss", s.loss},
        {"received", s.received}, {"lost", s.lost}, {"reordered", s.reordered},
        {"duplicated", s.duplicated}, {"late", s.late}, {"silence_ms", s.silence_ms},
        {"health", to_string(s.health)},
        {"session_up", view_.link.session_up}, {"window_ms", view_.link.window_ms},
        {"edge_rejects", view_.link.auth_rejects}, {"rejected", rejects}}},
      {"commands", {{"sent", commands}, {"dropped", sender_.dropped()},
                    {"send_failures", send_failures_}}},
      {"telemetry_received", telemetry_received_},
      {"frames", {{"completed", frames_.stats().completed}, {"decoded", frames_decoded_},
                  {"undecodable", frames_undecodable_}}},
      {"robot", {{"liveness", view_.robot.status.liveness}, {"fell", view_.robot.status.fell},
                 {"estopped", view_.robot.status.estopped},
                 {"pickup", to_string(view_.robot.status.pickup)}}},
      {"recording", {{"path", config_.record_path},
                     {"messages", recorder_ ? recorder_->messages() : recorded_messages_},
                     {"dropped", recorder_ ? recorder_->dropped() : recording_dropped_}}},
      {"duration_s", static_cast<double>(now() - start_us_) * 1e-6},
  };
}

}  // namespace fogbot::console
