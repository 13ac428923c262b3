#include "edge_agent/edge_node.hpp"

#include <iostream>
#include <string>
#include <type_traits>
#include <variant>

#include "edge_agent/telemetry.hpp"
#include "edge_agent/wire_mapping.hpp"
#include "protocol/frame_assembly.hpp"

namespace fogbot::edge {
namespace {

using protocol::SessionKeeper;

constexpr std::int64_t kTracePeriodUs = 100'000;

std::int64_t now() { return transport::now_us(); }

void log(const std::string& line) { std::cerr << "fogbot-edge: " << line << std::endl; }

EdgeConfig with_robot_heights(EdgeConfig core, const HeightRange& range) {
  core.height.min_m = range.min_m;
  core.height.max_m = range.max_m;
  core.height.start_m = range.start_m;
  return core;
}

// The edge events worth a line in the edge's log.
bool logged(EdgeEvent kind) {
  switch (kind) {
    case EdgeEvent::estop_latched:
    case EdgeEvent::estop_released:
    case EdgeEvent::link_lost:
    case EdgeEvent::link_restored:
    case EdgeEvent::pickup_cancelled_by_operator:
    case EdgeEvent::pickup_cancelled:
    case EdgeEvent::pickup_started: return true;
    case EdgeEvent::none:
    case EdgeEvent::source_on:
    case EdgeEvent::window_expired:
    case EdgeEvent::deadman_released:
    case EdgeEvent::stop_received:
    case EdgeEvent::stale_dropped: return false;
  }
  return false;
}

}  // namespace

EdgeNode::EdgeNode(transport::asio::io_context& io, const EdgeNodeConfig& config, Balancer& balancer)
    : config_(config),
      balancer_(balancer),
      unit_(with_robot_heights(config.core, balancer.height_range())),
      session_(config.session, protocol::Hello{protocol::PeerRole::robot, 0, "edge-" + std::to_string(config.key.id)},
               now()),
      start_us_(now()),
      tick_(io, config.core.tick_us, [this](std::int64_t t) { tick(t); }) {
  keys_.add(config.server_id, protocol::PeerRole::server, config.key.key);
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config.bind, keys_, config.key.id,
      [this](const protocol::Packet& p, const transport::udp::endpoint&) { on_packet(p); });
  log("robot " + std::to_string(config.key.id) + " on " + transport::to_string(endpoint_->local_endpoint()) +
      ", server " + transport::to_string(config.server) + ", liveness " + to_string(config.core.mode));
}

void EdgeNode::shutdown() {
  stopping_ = true;
  tick_.stop();
  endpoint_->close();
}

void EdgeNode::send(const protocol::Message& message) { endpoint_->send(config_.server, config_.key.key, message); }

void EdgeNode::on_packet(const protocol::Packet& packet) {
  const std::int64_t t = now();
  if (session_.on_datagram(t) == SessionKeeper::Change::heard_again) unit_.on_link_state(true, t);
  const protocol::ClockSync& clock = session_.clock();
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, protocol::Drive>) {
          ++counters_.drives;
          if (!clock.valid()) {  // the command's age cannot be judged yet
            ++counters_.drives_unsynced;
            return;
          }
          DriveCommand c;
          c.source = source_of(m.source);
          c.seq = m.origin_seq;
          c.sent_us = clock.to_local(m.origin_time_us);
          c.linear_mps = m.linear_mps;
          c.yaw_rate_radps = m.yaw_rate_radps;
          c.height_rate_mps = m.height_rate_mps;
          c.deadman = m.deadman;
          c.ttl_ms = m.ttl_ms;
          if (unit_.on_drive(c, t) == DriveVerdict::accepted) stops_.on_command_sent(c.sent_us);
        } else if constexpr (std::is_same_v<M, protocol::Stop>) {
          ++counters_.stops;
          if (clock.valid()) stops_.on_stop_sent(clock.to_local(m.origin_time_us));
          unit_.on_stop(source_of(m.source), m.origin_seq, t);
        } else if constexpr (std::is_same_v<M, protocol::EStop>) {
          ++counters_.estops;
          if (!unit_.estop_latched() && clock.valid()) stops_.on_stop_sent(clock.to_local(m.origin_time_us));
          unit_.on_estop(t);
        } else if constexpr (std::is_same_v<M, protocol::EStopRelease>) {
          unit_.on_estop_release(t);
        } else if constexpr (std::is_same_v<M, protocol::Arm>) {
          if (unit_.on_arm(arm_request_of(m.action), m.origin_seq)) {
            ++counters_.arm_requests;
            log(std::string("arm action ") + protocol::to_string(m.action));
          }
        } else if constexpr (std::is_same_v<M, protocol::Mode>) {
          // A start fences the pickup commands sent before it: the relay's send time, mapped to ours.
          const std::int64_t sent_us = clock.valid() ? clock.to_local(packet.header.send_time_us) : t;
          unit_.on_mode(mode_request_of(m.mode), m.origin_seq, sent_us, t);
        } else if constexpr (std::is_same_v<M, protocol::Ping>) {
          send(protocol::Pong{m.ping_id, packet.header.send_time_us, t});
        } else if constexpr (std::is_same_v<M, protocol::Pong>) {
          session_.on_pong(m, packet.header.send_time_us, t);
        } else if constexpr (std::is_same_v<M, protocol::HelloAck>) {
          const bool was_registered = session_.registered();
          session_.on_hello_ack(m);
          if (!was_registered) {
            log(session_.registered() ? "registered with the server" : "the server refused registration");
          }
        }
      },
      packet.message);
}

void EdgeNode::tick(std::int64_t t) {
  if (!ticked_) {
    ticked_ = true;
    start_us_ = t;
    next_telemetry_us_ = next_trace_us_ = t;
  }
  const SessionKeeper::Due due = session_.tick(t);
  if (due.change == SessionKeeper::Change::went_silent) {
    unit_.on_link_state(false, t);
    log("link to the server lost");
  }
  // The balancer's link is part of the command path: down, the set-point ramps to rest here too.
  const bool balancer_up = balancer_.connected();
  unit_.on_balancer_link_state(balancer_up, t);
  if (balancer_up != balancer_up_) {
    balancer_up_ = balancer_up;
    const char* text = balancer_up ? "balancer link up" : "balancer link down";
    log(text);
    send(protocol::Event{protocol::EventCode::info, text});
  }
  const TickOutput out = unit_.tick(t);
  stops_.on_tick(out, t);
  raise_events(out);
  balancer_.command(BalancerSetpoint{out.setpoint, out.arm}, t);

  if (auto frame = balancer_.take_frame()) send_frame(*frame);
  if (t >= next_telemetry_us_) {
    next_telemetry_us_ = t + config_.telemetry_period_us;
    const TelemetryFacts facts{t, unit_.estop_latched(), unit_.source_status(Source::teleop),
                               unit_.source_status(Source::pickup), endpoint_->receiver().rejected_total()};
    send(to_telemetry(out, balancer_.report(), facts));
    ++counters_.telemetry_sent;
  }
  if (due.hello) send(*due.hello);
  if (due.ping) send(*due.ping);
  if (config_.trace && t >= next_trace_us_) {
    next_trace_us_ = t + kTracePeriodUs;
    write_trace(out, t);
  }
  if (config_.duration_s > 0 && run_s(t) >= config_.duration_s) {
    log("duration reached");
    shutdown();
  }
}

void EdgeNode::raise_events(const TickOutput& out) {
  for (std::size_t i = 0; i < out.event_count; ++i) {
    const EventRecord& event = out.events[i];
    if (event.kind == EdgeEvent::window_expired) ++counters_.window_expiries;
    if (event.kind == EdgeEvent::pickup_cancelled_by_operator) ++counters_.pickup_cancels_by_operator;
    if (logged(event.kind)) log(std::string("event ") + to_string(event.kind));
    if (auto code = event_code_of(event.kind)) {
      std::string text = to_string(event.kind);
      if (event.source) text += std::string(" ") + to_string(*event.source);
      send(protocol::Event{*code, std::move(text)});
    }
  }
}

void EdgeNode::send_frame(const CameraImage& image) {
  const protocol::FrameInfo info{++frame_id_, image.capture_us, static_cast<std::uint16_t>(image.width_px),
                                 static_cast<std::uint16_t>(image.height_px)};
  const std::size_t n =
      protocol::for_each_fragment(info, image.jpeg, [this](const protocol::FrameFragment& f) { send(f); });
  if (n == 0) return;
  ++counters_.frames_sent;
  counters_.fragments_sent += n;
}

}  // namespace fogbot::edge
