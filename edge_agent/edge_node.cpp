#include "edge_agent/edge_node.hpp"

#include <iostream>
#include <stdexcept>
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

AttachConfig attach_config(const EdgeNodeConfig& config) {
  AttachConfig attach;
  attach.node_ids.clear();
  for (const transport::RelayNode& node : config.nodes) attach.node_ids.push_back(node.id);
  attach.silence_us = config.session.silence_us;
  attach.refusal_wait_us = config.session.hello_period_us;
  attach.first_epoch = config.first_epoch != 0 ? config.first_epoch : transport::wall_us();
  return attach;
}

protocol::PacerConfig pacer_config(const VideoRateConfig& video) {
  protocol::PacerConfig pacer;
  switch (video.mode) {
    case VideoRateMode::adaptive: pacer.rate_kbps = video.control.unpaced_start ? 0 : video.control.start_kbps; break;
    case VideoRateMode::fixed: pacer.rate_kbps = video.fixed_kbps; break;
    case VideoRateMode::off: pacer.rate_kbps = 0; break;
  }
  return pacer;
}

const EdgeNodeConfig& validated(const EdgeNodeConfig& config) {
  config.fec_policy.validate();
  config.video.validate();
  return config;
}

}  // namespace

void VideoRateConfig::validate() const {
  control.validate();
  quality.validate();
  if (mode == VideoRateMode::fixed && !(fixed_kbps > 0)) throw std::invalid_argument("video rate: fixed_kbps must be > 0");
  if (!(frame_rate_hz > 0)) throw std::invalid_argument("video rate: frame_rate_hz must be > 0");
}

EdgeNode::EdgeNode(transport::asio::io_context& io, const EdgeNodeConfig& config, Balancer& balancer,
                   CameraCapture* camera)
    : config_(validated(config)),
      balancer_(balancer),
      camera_(camera),
      attach_(attach_config(config), now()),
      unit_(with_robot_heights(config.core, balancer.height_range())),
      session_(config.session, hello(attach_.epoch()), now()),
      start_us_(now()),
      camera_loss_(protocol::LossEstimateConfig{}),
      pacer_(pacer_config(config.video)),
      rate_(config.video.control),
      tick_(io, config.core.tick_us, [this](std::int64_t t) { tick(t); }) {
  if (config.camera_info) camera_info_.emplace(*config.camera_info);
  // Every node of the fleet shares this robot's key; the node's id says which one sent a datagram.
  for (const transport::RelayNode& node : config.nodes) keys_.add(node.id, protocol::PeerRole::server, config.key.key);
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config.bind, keys_, config.key.id,
      [this](const protocol::Packet& p, const transport::udp::endpoint& from) { on_packet(p, from); });
  log("robot " + std::to_string(config.key.id) + " on " + transport::to_string(endpoint_->local_endpoint()) +
      ", relay node(s) " + transport::to_string(config.nodes) + ", epoch " + std::to_string(attach_.epoch()) +
      ", liveness " + to_string(config.core.mode));
}

protocol::Hello EdgeNode::hello(std::uint64_t epoch) const {
  return protocol::Hello{protocol::PeerRole::robot, 0, "edge-" + std::to_string(config_.key.id), epoch};
}

void EdgeNode::shutdown() {
  stopping_ = true;
  tick_.stop();
  endpoint_->close();
}

void EdgeNode::send(const protocol::Message& message) {
  endpoint_->send(config_.nodes[attach_.attached()].address, config_.key.key, message);
}

void EdgeNode::on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from) {
  const std::int64_t t = now();
  // The attached node alone is obeyed: nothing of another node reaches the session or the unit.
  switch (attach_.admit(packet.header.sender_id, transport::node_at(config_.nodes, from), t)) {
    case Admission::obey: break;
    case Admission::other_node:
    case Admission::wrong_address: return;  // counted per node by the policy
    case Admission::unknown_node: ++counters_.dropped_unknown_node; return;
  }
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
          note_drive_arrival(m.origin_seq, static_cast<double>(t - c.sent_us) * 1e-3, t);
          if (unit_.on_drive(c, t) == DriveVerdict::accepted) {
            stops_.on_command_sent(c.sent_us);
            attach_.on_command_obeyed(true, t);
          }
        } else if constexpr (std::is_same_v<M, protocol::Stop>) {
          ++counters_.stops;
          if (clock.valid()) stops_.on_stop_sent(clock.to_local(m.origin_time_us));
          unit_.on_stop(source_of(m.source), m.origin_seq, t);
          attach_.on_command_obeyed(false, t);
        } else if constexpr (std::is_same_v<M, protocol::EStop>) {
          ++counters_.estops;
          if (!unit_.estop_latched() && clock.valid()) stops_.on_stop_sent(clock.to_local(m.origin_time_us));
          unit_.on_estop(t);
          attach_.on_command_obeyed(false, t);
        } else if constexpr (std::is_same_v<M, protocol::EStopRelease>) {
          unit_.on_estop_release(t);
          attach_.on_command_obeyed(false, t);
        } else if constexpr (std::is_same_v<M, protocol::Arm>) {
          if (unit_.on_arm(arm_request_of(m.action), m.origin_seq)) {
            ++counters_.arm_requests;
            log(std::string("arm action ") + protocol::to_string(m.action));
          }
          attach_.on_command_obeyed(false, t);
        } else if constexpr (std::is_same_v<M, protocol::Mode>) {
          // A start fences the pickup commands sent before it: the relay's send time, mapped to ours.
          const std::int64_t sent_us = clock.valid() ? clock.to_local(packet.header.send_time_us) : t;
          unit_.on_mode(mode_request_of(m.mode), m.origin_seq, sent_us, t);
          attach_.on_command_obeyed(false, t);
        } else if constexpr (std::is_same_v<M, protocol::Ping>) {
          send(protocol::Pong{m.ping_id, packet.header.send_time_us, t});
        } else if constexpr (std::is_same_v<M, protocol::Pong>) {
          session_.on_pong(m, packet.header.send_time_us, t);
        } else if constexpr (std::is_same_v<M, protocol::HelloAck>) {
          const bool was_registered = session_.registered();
          session_.on_hello_ack(m);
          attach_.on_hello_result(m.result == protocol::HelloResult::accepted, t);
          if (!was_registered && session_.registered()) {
            refusal_logged_.reset();
            log("registered with relay node " + std::to_string(attach_.attached_id()) + " (epoch " +
                std::to_string(attach_.epoch()) + ")");
            if (camera_info_) camera_info_->on_registered(t);
          } else if (!was_registered) {
            const auto refusal = std::make_tuple(attach_.attached_id(), attach_.epoch(), m.result);
            if (refusal_logged_ != refusal) {
              refusal_logged_ = refusal;
              log("refused by relay node " + std::to_string(attach_.attached_id()) + " (epoch " +
                  std::to_string(attach_.epoch()) + "): " + protocol::to_string(m.result) + ", " +
                  protocol::explain(m.result) + "; " +
                  (attach_.nodes() > 1 ? "moving to the next node of --server" : "saying hello again"));
            }
          }
        } else if constexpr (std::is_same_v<M, protocol::CameraFeedback>) {
          on_camera_feedback(m, packet.header.send_time_us, t);
        } else if constexpr (std::is_same_v<M, protocol::CameraInfoAck>) {
          if (camera_info_ && !camera_info_->acknowledged() && camera_info_->on_ack(m)) {
            log("the server took the camera: " + camera::describe(camera_info_->info().camera));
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
  const std::size_t previous = attach_.attached();
  if (const auto move = attach_.tick(t)) move_to(*move, previous, t);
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

  if (camera_ != nullptr) {
    if (auto frame = camera_->take()) send_frame(*frame, t);
    if (camera_->stopped() && !camera_stop_logged_) {
      camera_stop_logged_ = true;
      log("camera stopped: " + camera_->status().why_stopped + " (the robot keeps running; the pickup sees no frames)");
    }
  } else if (auto frame = balancer_.take_frame()) {
    send_frame(*frame, t);
  }
  release_video(t);
  if (camera_info_ && session_.registered()) {
    if (auto info = camera_info_->due(t)) send(*info);
  }
  if (t >= next_telemetry_us_) {
    next_telemetry_us_ = t + config_.telemetry_period_us;
    const TelemetryFacts facts{t, unit_.estop_latched(), unit_.source_status(Source::teleop),
                               unit_.source_status(Source::pickup), endpoint_->receiver().rejected_total(),
                               camera_ != nullptr && camera_->stopped()};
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

void EdgeNode::move_to(const AttachMove& move, std::size_t previous, std::int64_t t) {
  // The robot has stopped by its own liveness by now (the teleop window, then the link time-out);
  // the move takes the link down in the unit as well, whatever the session noticed first.
  unit_.on_relay_moved(t);
  session_.move_to(hello(move.epoch), t);
  log(std::string("leaving relay node ") + std::to_string(config_.nodes[previous].id) + " (" + to_string(attach_.last_cause()) +
      "): attaching to relay node " + std::to_string(move.node_id) + " at " +
      transport::to_string(config_.nodes[move.index].address) + " (epoch " + std::to_string(move.epoch) + ")");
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

void EdgeNode::note_drive_arrival(std::uint64_t origin_seq, double age_ms, std::int64_t t) {
  if (drive_age_ms_.size() < kDriveAgeSamples) {
    drive_age_ms_.push_back(age_ms);
  } else {
    drive_age_ms_[drive_age_next_] = age_ms;
    drive_age_next_ = (drive_age_next_ + 1) % kDriveAgeSamples;
  }
  if (config_.trace && trace_drives_.size() < kTraceDrives) {
    trace_drives_.push_back({static_cast<double>(origin_seq), static_cast<double>(t) * 1e-6, age_ms});
  }
}

void EdgeNode::send_frame(const CameraImage& image, std::int64_t t) {
  const protocol::FrameInfo info{++frame_id_, image.capture_us, static_cast<std::uint16_t>(image.width_px),
                                 static_cast<std::uint16_t>(image.height_px)};
  const std::size_t data = protocol::fragment_count(image.jpeg.size());
  const std::uint8_t parity =
      config_.fec ? protocol::parity_for(data, camera_loss_.loss(), camera_loss_.mean_burst(), config_.fec_policy) : 0;
  // The fragments go to the pacer, which lets them out at the link's rate (all at once with
  // --video-rate off); the datagrams of control are sent at once and never wait behind them.
  frame_fragments_.clear();
  const protocol::FragmentsSent sent = fragmenter_.send(
      info, image.jpeg, parity, [this](const protocol::FrameFragment& f) { frame_fragments_.push_back(f); });
  if (sent.data == 0) return;
  pacer_.add_frame(frame_fragments_);
  frame_fragments_.clear();  // their data viewed the image and the fragmenter's buffer
  ++counters_.frames_sent;
  counters_.fragments_sent += sent.data;
  counters_.jpeg_bytes_sent += image.jpeg.size();
  counters_.parity_fragments_sent += sent.parity;
  counters_.parity_bytes_sent += sent.parity_bytes;
  release_video(t);
  if (config_.video.mode != VideoRateMode::adaptive || image.jpeg_quality == 0) return;
  const int quality = protocol::next_jpeg_quality(image.jpeg_quality, image.jpeg.size() + sent.parity_bytes,
                                                  rate_.target_kbps(), config_.video.frame_rate_hz, config_.video.quality);
  if (quality != (jpeg_quality_ != 0 ? jpeg_quality_ : image.jpeg_quality)) {
    jpeg_quality_ = quality;
    ++counters_.quality_changes;
    if (camera_ != nullptr) {
      camera_->set_jpeg_quality(quality);
    } else {
      balancer_.set_jpeg_quality(quality);
    }
  }
}

void EdgeNode::release_video(std::int64_t t) {
  pacer_.release(t, [this](const protocol::FrameFragment& f) { send(f); });
}

void EdgeNode::on_camera_feedback(const protocol::CameraFeedback& feedback, std::int64_t receiver_time_us,
                                  std::int64_t t) {
  ++counters_.camera_feedbacks;
  camera_loss_.on_feedback(feedback);
  const std::uint64_t paced = pacer_.counts().bytes_sent;
  const double sent_kbps = last_feedback_us_ != 0 && t > last_feedback_us_
                               ? static_cast<double>(paced - paced_bytes_at_feedback_) * 8000.0 /
                                     static_cast<double>(t - last_feedback_us_)
                               : 0.0;
  paced_bytes_at_feedback_ = paced;
  last_feedback_us_ = t;
  if (config_.video.mode != VideoRateMode::adaptive) return;
  rate_.on_feedback(feedback, receiver_time_us, sent_kbps);
  pacer_.set_rate_kbps(rate_.pacing_kbps());
}

}  // namespace fogbot::edge
