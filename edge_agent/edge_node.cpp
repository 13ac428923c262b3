#include "edge_agent/edge_node.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include "common/percentiles_json.hpp"
#include "protocol/frame_assembly.hpp"

namespace fogbot::edge {
namespace {

using protocol::EventCode;

std::int64_t now() { return transport::now_us(); }

void log(const std::string& line) { std::cerr << "fogbot-edge: " << line << std::endl; }

Source source_of(protocol::CommandSource s) {
  return s == protocol::CommandSource::pickup ? Source::pickup : Source::teleop;
}

std::optional<EventCode> code_of(EdgeEvent e) {
  switch (e) {
    case EdgeEvent::window_expired: return EventCode::window_expired;
    case EdgeEvent::stop_received: return EventCode::stop_received;
    case EdgeEvent::estop_latched: return EventCode::estop_latched;
    case EdgeEvent::estop_released: return EventCode::estop_released;
    case EdgeEvent::link_lost: return EventCode::link_lost;
    case EdgeEvent::link_restored: return EventCode::link_restored;
    case EdgeEvent::pickup_cancelled_by_operator: return EventCode::pickup_cancelled_by_operator;
    default: return std::nullopt;
  }
}

protocol::LivenessState to_wire(LivenessState state) {
  switch (state) {
    case LivenessState::stopped: return protocol::LivenessState::stopped;
    case LivenessState::active: return protocol::LivenessState::active;
    case LivenessState::holding: return protocol::LivenessState::holding;
    case LivenessState::ramping_down: return protocol::LivenessState::ramping_down;
    case LivenessState::estopped: return protocol::LivenessState::estopped;
    case LivenessState::link_lost: return protocol::LivenessState::link_lost;
  }
  return protocol::LivenessState::stopped;
}

protocol::CommandSource to_wire(Source source) {
  switch (source) {
    case Source::teleop: return protocol::CommandSource::teleop;
    case Source::pickup: return protocol::CommandSource::pickup;
  }
  return protocol::CommandSource::teleop;
}

nlohmann::json summary(const std::vector<double>& v) {
  using stats::Stat;
  return stats::to_json(stats::summarize(v), {Stat::median, Stat::p95, Stat::p99, Stat::max});
}

}  // namespace

EdgeNode::EdgeNode(transport::asio::io_context& io, const EdgeNodeConfig& config, Balancer& balancer)
    : config_(config),
      balancer_(balancer),
      unit_([&] {
        EdgeConfig core = config.core;
        const HeightRange range = balancer.height_range();
        core.height.min_m = range.min_m;
        core.height.max_m = range.max_m;
        core.height.start_m = range.start_m;
        return core;
      }()),
      timer_(io) {
  keys_.add(config.server_id, protocol::PeerRole::server, config.key.key);
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config.bind, keys_, config.key.id,
      [this](const protocol::Packet& p, const transport::udp::endpoint& from) { on_packet(p, from); });
  start_us_ = now();
  last_rx_us_ = start_us_;
  next_tick_us_ = start_us_;
  log("robot " + std::to_string(config.key.id) + " on " + transport::to_string(endpoint_->local_endpoint()) +
      ", server " + transport::to_string(config.server) + ", liveness " + to_string(config.core.mode));
  schedule_tick();
}

void EdgeNode::shutdown() {
  if (!stopping_) check_pickup(now(), balancer_.truth());  // a pickup that completed since the last check still counts
  stopping_ = true;
  timer_.cancel();
  endpoint_->close();
}

void EdgeNode::send(const protocol::Message& message) { endpoint_->send(config_.server, config_.key.key, message); }

void EdgeNode::on_packet(const protocol::Packet& packet, const transport::udp::endpoint&) {
  const std::int64_t t = now();
  last_rx_us_ = t;
  if (!link_up_) {
    link_up_ = true;
    unit_.on_link_state(true, t);
  }
  std::visit(
      [&](const auto& m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, protocol::Drive>) {
          ++counters_.drives;
          if (!clock_.valid()) {  // the command's age cannot be judged yet
            ++counters_.drives_unsynced;
            return;
          }
          DriveCommand c;
          c.source = source_of(m.source);
          c.seq = m.origin_seq;
          c.sent_us = clock_.to_local(m.origin_time_us);
          c.linear_mps = m.linear_mps;
          c.yaw_rate_radps = m.yaw_rate_radps;
          c.height_rate_mps = m.height_rate_mps;
          c.deadman = m.deadman;
          c.ttl_ms = m.ttl_ms;
          if (unit_.on_drive(c, t) == DriveVerdict::accepted) {
            stops_.on_command_sent(c.sent_us);
            // The cloud controller's first command starts the pickup for the report as well, should
            // every copy of the relayed mode message have been lost.
            if (c.source == Source::pickup && !pickup_active_) start_pickup(t);
          }
        } else if constexpr (std::is_same_v<M, protocol::Stop>) {
          ++counters_.stops;
          if (clock_.valid()) stops_.on_stop_sent(clock_.to_local(m.origin_time_us));
          unit_.on_stop(source_of(m.source), m.origin_seq, t);
        } else if constexpr (std::is_same_v<M, protocol::EStop>) {
          ++counters_.estops;
          if (!unit_.estop_latched() && clock_.valid()) stops_.on_stop_sent(clock_.to_local(m.origin_time_us));
          unit_.on_estop(t);
          arm_request_ = ArmRequest::none;
        } else if constexpr (std::is_same_v<M, protocol::EStopRelease>) {
          unit_.on_estop_release(t);
        } else if constexpr (std::is_same_v<M, protocol::Arm>) {
          // Copies of one request share origin_seq; only a new one starts an action, never while e-stopped.
          if (m.origin_seq != last_arm_origin_seq_ && !unit_.estop_latched()) {
            last_arm_origin_seq_ = m.origin_seq;
            arm_request_ = arm_request_of(m.action);
            ++arm_seq_;
            ++counters_.arm_requests;
            log(std::string("arm action ") + std::to_string(static_cast<int>(m.action)));
          }
        } else if constexpr (std::is_same_v<M, protocol::Mode>) {
          if (m.mode == protocol::ModeKind::start_pickup) {
            // Copies of one request share origin_seq: the first lifts a cancel and fences the IBVS
            // commands sent before the request (the server's time, mapped to ours).
            if (m.origin_seq != last_start_origin_seq_) {
              last_start_origin_seq_ = m.origin_seq;
              unit_.start_pickup(clock_.valid() ? clock_.to_local(packet.header.send_time_us) : t, t);
            }
            if (!pickup_active_) start_pickup(t);
          } else if (m.mode == protocol::ModeKind::cancel_pickup || m.mode == protocol::ModeKind::teleop) {
            if (pickup_active_) log("pickup cancelled");
            pickup_active_ = false;
            unit_.cancel_pickup(t);
          }
        } else if constexpr (std::is_same_v<M, protocol::Ping>) {
          send(protocol::Pong{m.ping_id, packet.header.send_time_us, t});
        } else if constexpr (std::is_same_v<M, protocol::Pong>) {
          clock_.add(m.ping_send_time_us, m.ping_recv_time_us, packet.header.send_time_us, t);
        } else if constexpr (std::is_same_v<M, protocol::HelloAck>) {
          if (!registered_) log(m.result == protocol::HelloResult::accepted ? "registered with the server"
                                                                             : "the server refused registration");
          registered_ = m.result == protocol::HelloResult::accepted;
        }
      },
      packet.message);
}

void EdgeNode::schedule_tick() {
  if (stopping_) return;
  const std::int64_t wait = std::max<std::int64_t>(0, next_tick_us_ - now());
  timer_.expires_after(std::chrono::microseconds(wait));
  timer_.async_wait([this](boost::system::error_code ec) {
    if (ec || stopping_) return;
    tick();
    schedule_tick();
  });
}

void EdgeNode::tick() {
  const std::int64_t t = now();
  const double late_ms = static_cast<double>(t - next_tick_us_) / 1000.0;
  max_tick_late_ms_ = std::max(max_tick_late_ms_, late_ms);
  if (late_ms > 2.5) ++counters_.late_ticks;
  // Fixed-rate schedule; after a long stall, resynchronise instead of bursting ticks.
  next_tick_us_ += config_.core.tick_us;
  if (t - next_tick_us_ > 10 * config_.core.tick_us) next_tick_us_ = t + config_.core.tick_us;
  ++counters_.ticks;

  if (link_up_ && t - last_rx_us_ > config_.link_timeout_us) {
    link_up_ = false;
    unit_.on_link_state(false, t);
    registered_ = false;  // a restarted server knows nothing of us: say hello again
    log("link to the server lost");
  }
  const TickOutput out = unit_.tick(t);
  stops_.on_tick(out, t);
  raise_events(out);
  balancer_.command(BalancerSetpoint{out.setpoint, arm_request_, arm_seq_}, t);
  last_out_ = out;

  if (auto frame = balancer_.take_frame()) send_frame(*frame);
  if (t >= next_telemetry_us_) {
    next_telemetry_us_ = t + config_.telemetry_period_us;
    send_telemetry(out, t);
  }
  if (t >= next_ping_us_) {
    next_ping_us_ = t + config_.ping_period_us;
    send(protocol::Ping{++ping_id_});
  }
  if (!registered_ && t >= next_hello_us_) {
    next_hello_us_ = t + config_.hello_period_us;
    send(protocol::Hello{protocol::PeerRole::robot, 0, "edge-" + std::to_string(config_.key.id)});
  }
  if (t >= next_truth_us_) {
    next_truth_us_ = t + 100'000;
    nlohmann::json truth = balancer_.truth();
    check_pickup(t, truth);
    if (config_.trace) write_trace(out, t, std::move(truth));
  }
  if (config_.duration_s > 0 && static_cast<double>(t - start_us_) * 1e-6 >= config_.duration_s) {
    log("duration reached");
    shutdown();
  }
}

void EdgeNode::raise_events(const TickOutput& out) {
  for (std::size_t i = 0; i < out.event_count; ++i) {
    const EdgeEvent kind = out.events[i].kind;
    if (kind == EdgeEvent::window_expired) ++counters_.window_expiries;
    if (kind == EdgeEvent::pickup_cancelled_by_operator) {
      ++counters_.pickup_cancels_by_operator;
      pickup_active_ = false;
    }
    if (kind == EdgeEvent::estop_latched || kind == EdgeEvent::estop_released ||
        kind == EdgeEvent::pickup_cancelled_by_operator || kind == EdgeEvent::link_lost ||
        kind == EdgeEvent::link_restored) {
      log(std::string("event ") + to_string(kind));
    }
    if (auto code = code_of(kind)) {
      const auto* source = out.events[i].source ? to_string(*out.events[i].source) : "";
      send(protocol::Event{*code, std::string(to_string(kind)) + (source[0] ? std::string(" ") + source : "")});
    }
  }
}

void EdgeNode::start_pickup(std::int64_t t) {
  pickup_active_ = true;
  pickup_started_us_ = t;
  ++pickup_.attempts;
  log("pickup started");
}

void EdgeNode::check_pickup(std::int64_t t, const nlohmann::json& truth) {
  // Judged on the simulation's truth once a pickup was started, whatever became of the pickup source
  // afterwards (the server stops it when the grasp is done, the operator may stop it too).
  if (pickup_.attempts > 0 && !pickup_.succeeded && truth.contains("box_clear_max_s") &&
      truth["box_clear_max_s"].get<double>() >= config_.pickup_hold_s) {
    pickup_.succeeded = true;
    pickup_.time_s = static_cast<double>(t - pickup_started_us_) * 1e-6;
    log("pickup succeeded: box held clear for " + std::to_string(config_.pickup_hold_s) + " s, " +
        std::to_string(pickup_.time_s) + " s after the start");
    send(protocol::Event{EventCode::pickup_succeeded, "box held clear"});
  }
}

void EdgeNode::write_trace(const TickOutput& out, std::int64_t t, nlohmann::json truth) {
  nlohmann::json record = {{"t_s", static_cast<double>(t - start_us_) * 1e-6},
                           {"mono_s", static_cast<double>(t) * 1e-6},
                           {"link_up", link_up_},
                           {"liveness", to_string(out.state)},
                           {"source", out.active_source ? to_string(*out.active_source) : "none"},
                           {"linear_mps", out.setpoint.linear_mps},
                           {"yaw_rate_radps", out.setpoint.yaw_rate_radps},
                           {"height_m", out.setpoint.height_m},
                           {"pickup_active", pickup_active_},
                           {"frames_sent", counters_.frames_sent}};
  if (auto r = balancer_.report()) record["arm_phase"] = protocol::to_string(r->arm_phase);
  if (!truth.empty()) record["truth"] = std::move(truth);
  config_.trace(record);
}

void EdgeNode::send_telemetry(const TickOutput& out, std::int64_t t) {
  protocol::Telemetry m;
  m.robot_time_us = t;
  m.liveness_state = to_wire(out.state);
  if (out.active_source) m.active_source = to_wire(*out.active_source);
  m.estopped = unit_.estop_latched();
  m.pickup_active = pickup_active_;
  if (auto r = balancer_.report()) {
    m.fell = r->fell;
    m.arm_phase = r->arm_phase;
    m.box_grasped = r->box_grasped;
    m.linear_mps = static_cast<float>(r->linear_mps);
    m.yaw_rate_radps = static_cast<float>(r->yaw_rate_radps);
    m.height_m = static_cast<float>(r->height_m);
    m.lean_rad = static_cast<float>(r->lean_rad);
    m.pitch_rad = static_cast<float>(r->pitch_rad);
    m.odom_x_m = static_cast<float>(r->odom_x_m);
    m.odom_y_m = static_cast<float>(r->odom_y_m);
    m.odom_heading_rad = static_cast<float>(r->odom_heading_rad);
  }
  m.setpoint_linear_mps = out.setpoint.linear_mps;
  m.setpoint_yaw_rate_radps = out.setpoint.yaw_rate_radps;
  auto link = [](const SourceStatus& s) {
    return protocol::SourceLink{static_cast<float>(s.window_us) / 1000.0F, static_cast<std::uint32_t>(s.received),
                                static_cast<std::uint32_t>(s.lost),     static_cast<std::uint32_t>(s.reordered),
                                static_cast<std::uint32_t>(s.duplicated), static_cast<std::uint32_t>(s.stale)};
  };
  m.teleop = link(unit_.source_status(Source::teleop));
  m.pickup = link(unit_.source_status(Source::pickup));
  m.rejected = static_cast<std::uint32_t>(endpoint_->receiver().rejected_total());
  send(m);
  ++counters_.telemetry_sent;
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

nlohmann::json EdgeNode::report() const {
  nlohmann::json stops = nlohmann::json::object();
  for (const auto& [cause, list] : stops_.samples()) {
    std::vector<double> ramp, zero;
    for (const auto& s : list) {
      ramp.push_back(s.to_ramp_ms);
      if (s.to_zero_ms >= 0) zero.push_back(s.to_zero_ms);
    }
    stops[cause] = {{"to_ramp_ms", summary(ramp)}, {"to_zero_ms", summary(zero)}, {"samples_ms", ramp}};
  }
  nlohmann::json rejected = nlohmann::json::object();
  for (std::size_t i = 1; i < protocol::kRejectReasons; ++i) {
    const auto n = endpoint_->receiver().rejects()[i];
    if (n) rejected[protocol::to_string(static_cast<protocol::Reject>(i))] = n;
  }
  auto source = [&](Source s) {
    const SourceStatus st = unit_.source_status(s);
    return nlohmann::json{{"window_ms", static_cast<double>(st.window_us) / 1000.0},
                          {"received", st.received},
                          {"lost", st.lost},
                          {"reordered", st.reordered},
                          {"duplicated", st.duplicated},
                          {"stale", st.stale},
                          {"fenced", st.fenced},
                          {"invalid", st.invalid}};
  };
  nlohmann::json truth = balancer_.truth();
  nlohmann::json r = {
      {"program", "fogbot-edge"},
      {"robot_id", config_.key.id},
      {"liveness", to_string(config_.core.mode)},
      {"run_s", static_cast<double>(now() - start_us_) * 1e-6},
      {"fell", truth.value("fell", false)},
      {"peak_lean_rad", truth.value("peak_lean_rad", 0.0)},
      {"pickup", {{"attempted", pickup_.attempts}, {"succeeded", pickup_.succeeded}, {"time_s", pickup_.time_s}}},
      {"stops", stops},
      {"window_expiries", counters_.window_expiries},
      {"pickup_cancels_by_operator", counters_.pickup_cancels_by_operator},
      {"sources", {{"teleop", source(Source::teleop)}, {"pickup", source(Source::pickup)}}},
      {"datagrams",
       {{"received", endpoint_->receiver().accepted()},
        {"rejected", rejected},
        {"sent", endpoint_->sent()},
        {"send_errors", endpoint_->send_errors()}}},
      {"drives", counters_.drives},
      {"drives_before_clock_sync", counters_.drives_unsynced},
      {"frames_sent", counters_.frames_sent},
      {"ticks", counters_.ticks},
      {"late_ticks", counters_.late_ticks},
      {"max_tick_late_ms", max_tick_late_ms_},
      {"clock", {{"offset_us", clock_.valid() ? clock_.offset_us() : 0}, {"min_rtt_us", clock_.valid() ? clock_.min_rtt_us() : 0}}},
      {"truth", truth},
  };
  return r;
}

}  // namespace fogbot::edge
