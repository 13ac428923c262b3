#include "console/console_app.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <iostream>
#include <span>
#include <sstream>

#include "console/core/action_feedback.hpp"

namespace fogbot::console {
namespace {

ConsoleConfig validated(ConsoleConfig config) {
  config.validate();
  return config;
}

InputArbiterConfig arbiter_config(const ConsoleConfig& config) {
  InputArbiterConfig arbiter;
  arbiter.keyboard = config.keyboard;
  if (!config.joystick_path.empty()) arbiter.joystick = config.joystick;
  arbiter.script = config.script.has_value();
  arbiter.observe = config.observe;
  if (config.foxglove && config.foxglove->teleop) arbiter.remote = config.foxglove->remote;
  return arbiter;
}

RelayRotationConfig rotation_config(const ConsoleConfig& config) {
  RelayRotationConfig rotation;
  rotation.nodes = config.nodes.size();
  rotation.silence_us = config.session.silence_us;
  rotation.refusal_wait_us = config.session.hello_period_us;
  return rotation;
}

std::string node_text(const transport::RelayNode& node) {
  return "node " + std::to_string(node.id) + " " + transport::to_string(node.address);
}

protocol::Hello hello_for(const ConsoleConfig& config) {
  return protocol::Hello{protocol::PeerRole::operator_console, config.robot_id,
                         "console-" + std::to_string(config.key.id)};
}

std::string seconds_text(std::int64_t duration_us) {
  std::ostringstream text;
  text << static_cast<double>(duration_us) * 1e-6;
  return text.str();
}

}  // namespace

ConsoleApp::ConsoleApp(transport::asio::io_context& io, ConsoleConfig config)
    : config_(validated(std::move(config))),
      arbiter_(arbiter_config(config_)),
      sender_(config_.sender),
      encoder_(transport::wall_us(), config_.ttl_ms),
      rotation_(rotation_config(config_), now()),
      session_(config_.session, hello_for(config_), now()),
      link_(config_.link),
      camera_(!config_.headless),
      recording_(config_.record_path, static_cast<std::uint64_t>(config_.record_max_mb * 1024.0 * 1024.0)),
      start_us_(now()) {
  for (const transport::RelayNode& n : config_.nodes) keys_.add(n.id, protocol::PeerRole::server, config_.key.key);
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config_.bind, keys_, config_.key.id,
      [this](const protocol::Packet& p, const transport::udp::endpoint& from) { on_packet(p, from); },
      [this](protocol::Reject, const transport::udp::endpoint&) { ++view_.link.local_rejects; });
  if (!config_.joystick_path.empty()) joystick_source_ = std::make_unique<JoystickSource>(config_.joystick_path);
  if (config_.script) script_.emplace(std::move(*config_.script), config_.script_run, start_us_);
  view_.link.server = node_text(node());
  view_.robot.input = to_string(arbiter_.main_input());
  publisher_.add_sink(&recording_);
  if (config_.foxglove) start_foxglove(io);
  if (!config_.headless) screen_ = std::make_unique<Screen>(config_.colour);
  next_draw_us_ = start_us_;
  std::cerr << "fogbot-console: operator " << config_.key.id << " for robot " << config_.robot_id
            << " via relay node(s) " << transport::to_string(config_.nodes) << " from "
            << transport::to_string(endpoint_->local_endpoint()) << "\n";
  tick_.emplace(io, config_.sender.tick_us, [this](std::int64_t now_us) { tick(now_us); });
}

ConsoleApp::~ConsoleApp() { close(); }

void ConsoleApp::event(const std::string& text) {
  view_.add_event(text);
  // With the screen up, stderr would scribble over it; the event list shows the line instead.
  if (!screen_) std::cerr << "fogbot-console: " << text << "\n";
  publisher_.console_event(text);
}

void ConsoleApp::shutdown() { begin_shutdown(now()); }

void ConsoleApp::begin_shutdown(std::int64_t now_us) {
  if (arbiter_.stopping()) return;
  // The shutdown's stop is the console's own, not the operator's: it goes to the sender only, not
  // into the command log or the event list.
  for (const PlayerAction& action : arbiter_.begin_shutdown(sender_.estop_latched())) {
    (void)sender_.push(action.kind, action.arm, action.tag_id);
  }
  // Let the stop's copies drain: one copy spacing more than their span, at any send rate.
  const SenderConfig& sender = config_.sender;
  stop_at_us_ = now_us + (sender.stop_copies + 1) * sender.copy_spacing_ticks * sender.tick_us;
}

void ConsoleApp::close() {
  screen_.reset();  // give the terminal back before anything else prints
  if (foxglove_) foxglove_->close();
  recording_.close();
  if (!config_.command_log_path.empty()) {
    std::ofstream log(config_.command_log_path, std::ios::trunc);
    log << command_log_.finish(now());
    config_.command_log_path.clear();
  }
}

void ConsoleApp::send(const protocol::Message& message) {
  if (!endpoint_->send(node().address, config_.key.key, message)) ++send_failures_;
}

void ConsoleApp::start_foxglove(transport::asio::io_context& io) {
  FoxgloveHubConfig hub;
  hub.metadata = {{"robot", std::to_string(config_.robot_id)},
                  {"operator", std::to_string(config_.key.id)},
                  {"server", transport::to_string(config_.nodes)},
                  {"mode", config_.observe ? "observe" : "operate"}};
  hub.session_id = std::to_string(transport::wall_us());
  // The Teleop panel publishes geometry_msgs/Twist (ROS 1 name) or geometry_msgs/msg/Twist (ROS 2).
  if (config_.foxglove->teleop) hub.publish_schemas = {"geometry_msgs/Twist", "geometry_msgs/msg/Twist"};
  foxglove_ = std::make_unique<FoxgloveServer>(io, config_.foxglove->listen, std::move(hub),
                                               [this](const ClientPublish& message) {
                                                 const std::string_view json(
                                                     reinterpret_cast<const char*>(message.payload.data()),
                                                     message.payload.size());
                                                 arbiter_.on_remote_twist(json, now());
                                               });
  publisher_.add_sink(foxglove_.get());
  const auto at = foxglove_->local_endpoint();
  std::cerr << "fogbot-console: Foxglove live view on ws://" << at.address().to_string() << ":" << at.port()
            << (config_.foxglove->teleop ? " (Teleop panel drives)" : "") << "\n";
}

void ConsoleApp::on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from) {
  const std::int64_t t = now();
  // What a node we left sends (it may be alive, only cut off) is not shown as the robot's state.
  if (packet.header.sender_id != node().id || from != node().address) {
    ++other_node_datagrams_;
    return;
  }
  rotation_.on_heard(t);
  session_.on_datagram(t);
  // The server's header sequence is shared by everything it sends to every peer, so its gaps are
  // not our loss; loss is measured on our own ping ids as their pongs return (round trip).
  link_.on_datagram(t);
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, protocol::HelloAck>) {
          on_hello_ack(m);
        } else if constexpr (std::is_same_v<M, protocol::Telemetry>) {
          ++telemetry_received_;
          apply_telemetry(m, view_.robot.status, view_.link);
          publisher_.telemetry(m);
        } else if constexpr (std::is_same_v<M, protocol::PickupStatus>) {
          // Only a status of the pickup the console follows acknowledges its start (it runs).
          if (apply_pickup_status(m, view_.robot.status, view_.pickup) && view_.pickup.active) {
            sender_.acknowledge(CommandKind::pickup_start);
          }
          publisher_.pickup(m);
        } else if constexpr (std::is_same_v<M, protocol::Detections>) {
          camera_.on_detections(m, t);
          publisher_.detections(m);
          std::array<std::int32_t, protocol::kMaxTagsPerFrame> ids{};
          const std::size_t count = std::min<std::size_t>(m.count, ids.size());
          for (std::size_t i = 0; i < count; ++i) ids[i] = m.tags[i].id;
          arbiter_.set_tags_in_view(std::span<const std::int32_t>(ids.data(), count));
        } else if constexpr (std::is_same_v<M, protocol::FrameFragment>) {
          const auto jpeg = camera_.on_fragment(m, t, session_.clock());
          if (!jpeg.empty()) {
            publisher_.camera(jpeg, m.width_px, m.height_px,
                              camera_.overlay(m.width_px, m.height_px, view_.pickup.target_size_px, t));
          }
        } else if constexpr (std::is_same_v<M, protocol::Event>) {
          on_robot_event(m);
        } else if constexpr (std::is_same_v<M, protocol::Ping>) {
          send(protocol::Pong{m.ping_id, packet.header.send_time_us, t});
        } else if constexpr (std::is_same_v<M, protocol::Pong>) {
          if (session_.on_pong(m, packet.header.send_time_us, t)) link_.on_rtt(session_.clock().last_rtt_us());
          link_.on_sequence(m.ping_id, t);
        }
      },
      packet.message);
}

void ConsoleApp::on_hello_ack(const protocol::HelloAck& ack) {
  rotation_.on_hello_result(ack.result == protocol::HelloResult::accepted, now());
  switch (session_.on_hello_ack(ack)) {
    case protocol::SessionKeeper::Change::accepted: event("session up: the server accepted us"); break;
    case protocol::SessionKeeper::Change::refused:
      event("the server refused the session (result " + std::to_string(static_cast<int>(ack.result)) + ")");
      break;
    case protocol::SessionKeeper::Change::none:
    case protocol::SessionKeeper::Change::went_silent:
    case protocol::SessionKeeper::Change::heard_again: break;
  }
  view_.link.session_up = session_.registered();
}

void ConsoleApp::on_robot_event(const protocol::Event& robot_event) {
  if (robot_event.code == protocol::EventCode::pickup_started) sender_.acknowledge(CommandKind::pickup_start);
  if (robot_event.code == protocol::EventCode::relay_moved) ++relay_moved_events_;
  const std::string line = apply_event(robot_event, view_.robot.status);
  publisher_.robot_event(robot_event);
  view_.add_event(line);
  if (!screen_) std::cerr << "fogbot-console: robot: " << line << "\n";
}

void ConsoleApp::push_action(const PlayerAction& action, std::int64_t now_us) {
  const std::optional<std::uint64_t> id = sender_.push(action.kind, action.arm, action.tag_id);
  command_log_.on_action(now_us, action.kind, action.arm, action.tag_id);
  apply_own_action(action, id ? std::optional(encoder_.action_seq(*id)) : std::nullopt, view_.robot.status);
  if (auto line = action_event(action)) event(*line);
}

void ConsoleApp::tick(std::int64_t t) {
  if (!arbiter_.stopping()) {
    read_inputs(t);
    run_script(t);
    if (config_.duration_s > 0 && static_cast<double>(t - start_us_) * 1e-6 >= config_.duration_s) {
      event("duration reached");
      begin_shutdown(t);
    }
  }
  send_commands(t);
  keep_session(t);
  update_link_view(t);
  draw(t);
  if (arbiter_.stopping() && t >= stop_at_us_) {
    stopped_ = true;
    tick_->stop();
    endpoint_->close();
  }
}

void ConsoleApp::read_inputs(std::int64_t t) {
  const std::vector<int> keys = screen_ ? screen_->read_keys() : std::vector<int>{};
  const std::vector<JsEvent> pad = joystick_source_ ? joystick_source_->poll(t) : std::vector<JsEvent>{};
  const LiveRequests live = arbiter_.on_live_input(keys, pad, t);
  for (const PlayerAction& action : live.actions) push_action(action, t);
  if (live.toggle_help) view_.show_help = !view_.show_help;
  if (live.quit) {
    event("quit");
    begin_shutdown(t);
  }
}

void ConsoleApp::run_script(std::int64_t t) {
  if (!script_) return;
  const ScriptRunTick step = script_->tick(t, session_.registered(), view_.robot.status);
  for (const std::string& line : step.events) event(line);
  if (step.played) {
    for (const PlayerAction& action : arbiter_.on_script(*step.played)) push_action(action, t);
    view_.script = script_->progress_line();
  }
  if (step.over) begin_shutdown(t);
}

void ConsoleApp::send_commands(std::int64_t t) {
  const InputDecision decision = arbiter_.decide(t);
  sender_.set_drive(decision.drive);
  command_log_.on_drive(t, decision.drive);
  view_.robot.driving = decision.drive.has_value() && !sender_.estop_latched();
  view_.robot.sent = decision.drive.value_or(DriveSetpoint{});
  for (const Command& command : sender_.tick()) {
    send(encoder_.encode(command, t));
    commands_sent_.add(command.kind);
    publisher_.command(command);
  }
  view_.robot.estop_latched = sender_.estop_latched();
}

void ConsoleApp::move_relay(std::size_t from_index, std::int64_t t) {
  session_.move_to(hello_for(config_), t);
  view_.link.server = node_text(node());
  event(relay_move_line(config_.robot_id, config_.nodes[from_index].id, to_string(rotation_.last_cause()), node().id,
                        transport::to_string(node().address)));
}

void ConsoleApp::keep_session(std::int64_t t) {
  const std::size_t before = rotation_.current();
  if (rotation_.tick(t)) move_relay(before, t);
  const bool was_registered = session_.registered();
  const protocol::SessionKeeper::Due due = session_.tick(t);
  if (due.ping) send(*due.ping);
  if (due.change == protocol::SessionKeeper::Change::went_silent && was_registered) {
    event("link lost: no datagram from the server for " + seconds_text(config_.session.silence_us) +
          " s; registering again");
  }
  if (due.hello) send(*due.hello);
  view_.link.session_up = session_.registered();
}

void ConsoleApp::update_link_view(std::int64_t t) {
  view_.link.stats = link_.snapshot(t);
  if (auto line = link_health_event(last_health_, view_.link.stats)) event(*line);
  last_health_ = view_.link.stats.health;
  publisher_.link(view_.link, t);
  view_.robot.status.link_up = view_.link.stats.health == LinkHealth::good ||
                               view_.link.stats.health == LinkHealth::degraded;
  view_.robot.speed_scale = arbiter_.keyboard().speed_scale();
  view_.robot.latched_mode = arbiter_.keyboard().latched();
  view_.robot.pickup_tag = arbiter_.keyboard().pickup_tag();
}

void ConsoleApp::draw(std::int64_t t) {
  if (!screen_ || t < next_draw_us_) return;
  next_draw_us_ = t + config_.draw_period_us;
  const auto [cols, rows] = screen_->camera_cells();
  camera_.render(cols, rows, view_.pickup.target_size_px, t, view_);
  screen_->draw(view_);
}

int ConsoleApp::exit_status() const { return script_ ? script_->exit_status() : 0; }

nlohmann::json ConsoleApp::report() const {
  const LinkSnapshot link = link_.snapshot(now());
  nlohmann::json report = console_report(ReportInputs{
      .script = script_ ? &*script_ : nullptr,
      .link = link,
      .link_view = view_.link,
      .rejects = endpoint_->receiver().rejects(),
      .commands = commands_sent_,
      .commands_dropped = sender_.dropped(),
      .send_failures = send_failures_,
      .relay = RelayFacts{node().id, rotation_.moves(), other_node_datagrams_, relay_moved_events_},
      .telemetry_received = telemetry_received_,
      .frames_completed = camera_.completed(),
      .frames_decoded = camera_.decoded(),
      .frames_undecodable = camera_.undecodable(),
      .view = camera_.quality().snapshot(now()),
      .view_ages = camera_.quality().arrival_ages(),
      .robot = view_.robot.status,
      .record_path = recording_.path(),
      .recorded_messages = recording_.messages(),
      .recording_dropped = recording_.dropped(),
      .duration_s = static_cast<double>(now() - start_us_) * 1e-6,
  });
  // The tick's timing: how late the 50 Hz sends ran (a stalled Foxglove client must not move it).
  if (tick_) {
    const TickSchedule& schedule = tick_->schedule();
    report["tick"] = {{"ticks", schedule.ticks()},
                      {"late", schedule.late_ticks()},
                      {"max_late_us", schedule.max_late_us()},
                      {"resyncs", schedule.resyncs()}};
  }
  if (foxglove_) {
    report["foxglove"] = foxglove_->report();
    if (const auto& remote = arbiter_.remote()) {
      report["foxglove"]["twists"] = {{"received", remote->received()}, {"rejected", remote->rejected()}};
    }
  }
  return report;
}

}  // namespace fogbot::console
