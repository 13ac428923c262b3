#include "server/server_node.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <iostream>

#include "common/percentiles_json.hpp"

namespace fogbot::server {
namespace {

constexpr std::int64_t kFinalStatusRepeatUs = 2'000'000;

using protocol::EventCode;
constexpr std::size_t kMaxSamples = 200'000;  // bounds on the report's sample vectors

std::int64_t now() { return transport::now_us(); }
void log(const std::string& line) { std::cerr << "fogbot-server: " << line << std::endl; }

void keep(std::vector<double>& v, double x) {
  if (v.size() < kMaxSamples) v.push_back(x);
}

nlohmann::json summary(const std::vector<double>& v) {
  using stats::Stat;
  return stats::to_json(stats::summarize(v), {Stat::median, Stat::p90, Stat::p99, Stat::max});
}

protocol::PickupPhase to_wire(ibvs::Phase phase) {
  switch (phase) {
    case ibvs::Phase::idle: return protocol::PickupPhase::idle;
    case ibvs::Phase::approach: return protocol::PickupPhase::approach;
    case ibvs::Phase::align_height: return protocol::PickupPhase::align_height;
    case ibvs::Phase::grasp: return protocol::PickupPhase::grasp;
    case ibvs::Phase::done: return protocol::PickupPhase::done;
    case ibvs::Phase::failed: return protocol::PickupPhase::failed;
    case ibvs::Phase::lost: return protocol::PickupPhase::lost;
    case ibvs::Phase::back_off: return protocol::PickupPhase::back_off;
  }
  return protocol::PickupPhase::idle;
}

}  // namespace

ibvs::PickupConfig default_pickup() {
  ibvs::PickupConfig c;
  c.target_size_px = 600.0 * 0.16 / 0.45;
  c.tolerance_size_px = 0.04 * c.target_size_px;
  // While the arms reach and close, the balancing robot shifts by a few centimetres to carry their
  // weight (docs/sim.md: within 4 cm), which changes the tag's size by up to 19 px at 0.45 m, and
  // commands still in flight over a delayed link move it a little further. A box moved by a person
  // moves much further (a 0.5 m dodge takes the tag out of the image, and the grasp then closes on
  // nothing, which the arms report as a failed grasp): judge "box moved" at 6 tolerances, not 2.
  c.box_moved_factor = 6;
  return c;
}

void validate(const ServerConfig& config) {
  if (config.max_sessions == 0 || config.max_sessions > 100000) throw std::invalid_argument("max sessions must be 1..100000");
  if (config.pickup_ttl_ms < 50) throw std::invalid_argument("pickup TTL must be >= 50 ms");
  if (config.stop_copies < 1 || config.stop_copies > 10) throw std::invalid_argument("stop copies must be 1..10");
  ibvs::validate(config.pickup, config.camera);
  config.detector.validate();
}

ServerNode::Robot::Robot(const ServerConfig& config)
    : assembler(protocol::AssemblerConfig{}), pickup(config.pickup, config.camera) {}

ServerNode::ServerNode(transport::asio::io_context& io, const ServerConfig& config, const protocol::Keyring& keys,
                       AccessList acl)
    : config_(config),
      keys_(keys),
      sessions_(keys, std::move(acl), config.max_sessions, config.session_timeout_us),
      service_timer_(io),
      ibvs_timer_(io) {
  ibvs::validate(config.pickup, config.camera);
  if (config.view) views_ = std::make_unique<ViewEncoder>(config.view_width_px, 60, config.worker_priority);
  const std::int64_t table_start = now();
  decode_table_ = vision::hold_decode_table(config.detector);
  const std::int64_t table_ms = (now() - table_start) / 1000;
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config.listen, keys, config.server_id,
      // A rejected datagram is counted by the endpoint's receiver and never reaches a session.
      [this](const protocol::Packet& p, const transport::udp::endpoint& from) { on_packet(p, from); });
  start_us_ = now();
  last_service_us_ = start_us_;
  log("listening on " + transport::to_string(endpoint_->local_endpoint()) + " with " + std::to_string(keys.size()) +
      " peer keys; IBVS at " + std::to_string(config.pickup.rate_hz) + " Hz; workers at " +
      vision::to_string(config.worker_priority) + " priority; " + config.detector.family + " decode table built in " +
      std::to_string(table_ms) + " ms");
  schedule(service_timer_, 5'000, &ServerNode::service);
  schedule(ibvs_timer_, static_cast<std::int64_t>(1e6 / config.pickup.rate_hz), &ServerNode::ibvs_tick);
}

ServerNode::~ServerNode() = default;

bool ServerNode::apply_net_priority() {
  if (config_.net_priority == vision::NetPriority::normal) {
    net_priority_applied_ = true;
    return true;
  }
  const bool applied = vision::apply_realtime_to_this_thread(vision::kNetRealtimePriority);
  const int error = errno;
  net_priority_applied_ = applied;
  if (applied) {
    log("network thread at SCHED_FIFO priority " + std::to_string(vision::kNetRealtimePriority) + " (--net-priority realtime)");
  } else {
    log(std::string("--net-priority realtime refused (") + std::strerror(error) +
        "; needs CAP_SYS_NICE, which root normally has, or RLIMIT_RTPRIO >= " + std::to_string(vision::kNetRealtimePriority) +
        "): the network thread stays at normal priority");
  }
  return applied;
}

void ServerNode::shutdown() {
  stopping_ = true;
  service_timer_.cancel();
  ibvs_timer_.cancel();
  endpoint_->close();
}

void ServerNode::schedule(transport::asio::steady_timer& timer, std::int64_t period_us, void (ServerNode::*fn)()) {
  if (stopping_) return;
  timer.expires_after(std::chrono::microseconds(period_us));
  timer.async_wait([this, &timer, period_us, fn](boost::system::error_code ec) {
    if (ec || stopping_) return;
    (this->*fn)();
    schedule(timer, period_us, fn);
  });
}

void ServerNode::send_to(const Session& peer, const protocol::Message& message) {
  const auto* key = keys_.find(peer.id);
  const auto it = addresses_.find(peer.id);
  if (key == nullptr || it == addresses_.end()) return;
  endpoint_->send(it->second, *key, message);
}

void ServerNode::to_operators(std::uint32_t robot_id, const protocol::Message& message) {
  for (Session* op : sessions_.operators_of(robot_id)) {
    send_to(*op, message);
    ++counters_.relayed_to_operator;
  }
}

ServerNode::Robot& ServerNode::robot_state(std::uint32_t robot_id) {
  auto it = robots_.find(robot_id);
  if (it == robots_.end()) it = robots_.emplace(robot_id, std::make_unique<Robot>(config_)).first;
  return *it->second;
}

void ServerNode::prepare_detector(Robot& r) {
  if (r.detector || r.detector_coming.valid()) return;
  // Off the network thread and at the workers' priority: starting a worker's threads and its first
  // allocations would otherwise delay every other peer's commands (built at normal priority, the
  // relay bench's added p99 once went from 1.2 ms to 92 ms). The decode table, the costly part, is
  // shared and was built at start-up (decode_table_). At idle priority the start can wait for the
  // CPU on a saturated machine (6.7 s in a soak of 8 trials on 2 cores when each worker still built
  // its own table), which is why that soak runs its servers with --worker-priority normal.
  r.detector_coming = std::async(std::launch::async, [detector = config_.detector, priority = config_.worker_priority] {
    vision::name_this_thread("fogbot-det-init");
    vision::apply_to_this_thread(priority);
    return std::make_unique<vision::DetectionWorker>(detector, priority);
  });
}

void ServerNode::on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from) {
  const std::int64_t t = now();
  const std::uint32_t id = packet.header.sender_id;
  if (const auto* hello = std::get_if<protocol::Hello>(&packet.message)) {
    ++counters_.hellos;
    const PeerAddress address{transport::to_string(from)};
    const bool known = sessions_.find(id) != nullptr;
    const auto result = sessions_.hello(id, *hello, address, t);
    addresses_[id] = from;
    protocol::HelloAck ack{result, 0, static_cast<std::uint32_t>(config_.session_timeout_us / 1000)};
    if (result == protocol::HelloResult::accepted) {
      Session* s = sessions_.find(id);
      ack.peer_id = s->bound_robot;
      if (!known) {
        log(std::string(protocol::to_string(s->role)) + " " + std::to_string(id) + " registered from " + address.text +
            (s->bound_robot ? " to drive robot " + std::to_string(s->bound_robot) : ""));
      }
    } else {
      ++counters_.not_allowed;
    }
    const auto* key = keys_.find(id);
    if (key) endpoint_->send(from, *key, ack);
    return;
  }
  // The address text is formatted only when a peer's address changes (NAT rebinding), not per datagram.
  const auto known_address = addresses_.find(id);
  const bool moved = known_address == addresses_.end() || known_address->second != from;
  Session* session = moved ? sessions_.heard(id, PeerAddress{transport::to_string(from)}, t) : sessions_.heard(id, t);
  if (session == nullptr) {
    ++counters_.unregistered;  // authenticated, but no hello yet: ask for one by ignoring it
    return;
  }
  if (moved) addresses_[id] = from;
  if (const auto* ping = std::get_if<protocol::Ping>(&packet.message)) {
    send_to(*session, protocol::Pong{ping->ping_id, packet.header.send_time_us, t});
    return;
  }
  if (const auto* pong = std::get_if<protocol::Pong>(&packet.message)) {
    session->clock.add(pong->ping_send_time_us, pong->ping_recv_time_us, packet.header.send_time_us, t);
    if (session->role == protocol::PeerRole::robot) {
      robot_state(id).pickup.set_round_trip_us(session->clock.smoothed_rtt_us());
    }
    return;
  }
  if (session->role == protocol::PeerRole::operator_console) {
    from_operator(*session, packet);
  } else {
    from_robot(*session, packet);
  }
  if (std::holds_alternative<protocol::Drive>(packet.message) || std::holds_alternative<protocol::Stop>(packet.message)) {
    keep(relay_us_, static_cast<double>(now() - t));
  }
}

void ServerNode::from_operator(Session& op, const protocol::Packet& packet) {
  Session* robot = op.bound_robot ? sessions_.find(op.bound_robot) : nullptr;
  const std::int64_t t = now();
  // Origin times are rewritten into the server's clock so that the edge can judge their age end to end.
  auto to_server_clock = [&](std::int64_t origin) { return op.clock.valid() ? op.clock.to_local(origin) : t; };
  std::visit(
      [&](auto m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, protocol::Drive>) {
          if (!op.clock.valid()) {
            ++counters_.unsynced_drives;  // its age cannot be judged: never forward it
            return;
          }
          m.source = protocol::CommandSource::teleop;  // an operator can only ever speak for teleop
          m.origin_time_us = to_server_clock(m.origin_time_us);
        } else if constexpr (std::is_same_v<M, protocol::Stop>) {
          m.source = protocol::CommandSource::teleop;
          m.origin_time_us = to_server_clock(m.origin_time_us);
        } else if constexpr (std::is_same_v<M, protocol::EStop> || std::is_same_v<M, protocol::EStopRelease>) {
          m.origin_time_us = to_server_clock(m.origin_time_us);
          if constexpr (std::is_same_v<M, protocol::EStop>) {
            if (auto it = robots_.find(op.bound_robot); it != robots_.end() && it->second->pickup_active) {
              end_pickup(op.bound_robot, *it->second, "e-stop", EventCode::pickup_failed);
            }
          }
        } else if constexpr (std::is_same_v<M, protocol::Mode>) {
          if (m.mode == protocol::ModeKind::start_pickup) {
            if (robot == nullptr) return;
            // Copies of one request share origin_seq: only the first starts (or restarts) a pickup.
            auto& last = last_mode_seq_[op.id];
            if (m.origin_seq != last) {
              last = m.origin_seq;
              start_pickup(op.bound_robot, t);
              // The robot must learn of the new pickup even if only one operator copy got here: the
              // first is forwarded as several copies (the edge acts on one).
              for (int i = 1; i < config_.stop_copies; ++i) send_to(*robot, m);
            }
          } else if (auto it = robots_.find(op.bound_robot); it != robots_.end() && it->second->pickup_active) {
            last_mode_seq_[op.id] = m.origin_seq;
            ++counters_.pickups_cancelled;
            end_pickup(op.bound_robot, *it->second, "cancelled by the operator", EventCode::info);
          }
        } else if constexpr (!std::is_same_v<M, protocol::Arm>) {
          return;  // operators send nothing else the robot needs
        }
        if (robot == nullptr) {
          ++counters_.no_robot;
          return;
        }
        send_to(*robot, m);
        ++counters_.relayed_to_robot;
      },
      packet.message);
}

void ServerNode::start_pickup(std::uint32_t robot_id, std::int64_t now_us) {
  Robot& r = robot_state(robot_id);
  r.final_status.reset();  // an earlier run's outcome must not be repeated into this one
  r.pickup.start(now_us);
  r.pickup_active = true;
  r.pickup_started_us = now_us;
  r.grasp_sent = false;
  r.last_phase = ibvs::Phase::idle;
  ++counters_.pickups_started;
  log("pickup started for robot " + std::to_string(robot_id));
  to_operators(robot_id, protocol::Event{EventCode::pickup_started, "automatic pickup started"});
}

void ServerNode::end_pickup(std::uint32_t robot_id, Robot& r, const char* why, protocol::EventCode code) {
  r.pickup.cancel(now());
  r.pickup_active = false;
  log(std::string("pickup of robot ") + std::to_string(robot_id) + " ended: " + why);
  if (Session* robot = sessions_.find(robot_id)) {
    // Stop the pickup source explicitly (several copies), instead of waiting for its window to expire.
    const std::int64_t t = now();
    ++r.pickup_seq;
    for (int i = 0; i < config_.stop_copies; ++i) {
      send_to(*robot, protocol::Stop{protocol::CommandSource::pickup, static_cast<std::uint8_t>(i), r.pickup_seq, t});
    }
    send_to(*robot, protocol::Mode{protocol::ModeKind::cancel_pickup, -1, r.pickup_seq});
  }
  to_operators(robot_id, protocol::Event{code, std::string("pickup ended: ") + why});
}

void ServerNode::from_robot(Session& robot, const protocol::Packet& packet) {
  Robot& r = robot_state(robot.id);
  const std::int64_t t = now();
  if (const auto* tel = std::get_if<protocol::Telemetry>(&packet.message)) {
    r.telemetry = *tel;
    r.have_telemetry = true;
    to_operators(robot.id, *tel);
    if (robot.clock.valid()) {
      r.pickup.on_robot_motion(ibvs::RobotMotion{robot.clock.to_local(tel->robot_time_us), tel->odom_x_m, tel->odom_y_m,
                                                 tel->odom_heading_rad, tel->height_m});
    }
    if (r.pickup_active && r.grasp_sent) {
      if (tel->arm_phase != protocol::ArmPhase::idle) r.grasp_acted = true;
      if (protocol::hands_on_box(tel->arm_phase)) r.pickup.on_hands_closed();
      if (tel->box_grasped && tel->arm_phase == protocol::ArmPhase::holding) {
        r.pickup.on_grasp_result(true, t);
        r.grasp_sent = false;
      } else if (tel->arm_phase == protocol::ArmPhase::failed) {
        r.pickup.on_grasp_result(false, t);
        r.grasp_sent = false;
      }
    }
  } else if (const auto* frag = std::get_if<protocol::FrameFragment>(&packet.message)) {
    if (r.assembler.add(*frag, t) == protocol::FrameAssembler::Result::complete) {
      const auto frame = r.assembler.frame();
      ++counters_.frames_completed;
      ++r.frames;
      prepare_detector(r);  // at the first frame: robots that never stream get no detector
      if (!r.detector) {
        ++r.frames_before_detector;
        return;
      }
      // One copy of the frame, handed over by move: the decode happens on the worker, never here.
      std::vector<std::uint8_t> jpeg(frame.bytes.begin(), frame.bytes.end());
      if (views_ && t - r.last_view_us >= static_cast<std::int64_t>(1e6 / config_.view_rate_hz) &&
          !sessions_.operators_of(robot.id).empty()) {
        r.last_view_us = t;
        views_->submit(robot.id, frame.info.frame_id, frame.info.capture_time_us, jpeg);
      }
      r.detector->submit(frame.info.frame_id, frame.info.capture_time_us, std::move(jpeg));
      keep(frame_us_, static_cast<double>(now() - t));
    }
  } else if (const auto* ev = std::get_if<protocol::Event>(&packet.message)) {
    if (ev->code == EventCode::pickup_cancelled_by_operator && r.pickup_active) {
      ++counters_.pickups_cancelled;
      r.pickup.cancel(t);
      r.pickup_active = false;
      log("pickup of robot " + std::to_string(robot.id) + " cancelled: the operator drove");
    }
    to_operators(robot.id, *ev);
  }
}

void ServerNode::service() {
  const std::int64_t t = now();
  for (auto& [id, r] : robots_) {
    if (!r->detector && r->detector_coming.valid() &&
        r->detector_coming.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
      r->detector = r->detector_coming.get();
    }
    if (!r->detector) continue;
    while (auto result = r->detector->take_result()) {
      keep(detect_ms_, result->timings.detect_ms);
      keep(total_ms_, result->timings.total_ms);
      keep(queue_ms_, result->timings.queue_ms);
      Session* robot = sessions_.find(id);
      const bool synced = robot && robot->clock.valid();
      // Feed the controller the target tag (or its absence), capture time on the server's clock.
      ibvs::Features f;
      f.capture_us = synced ? robot->clock.to_local(result->capture_us) : t;
      const int want = r->pickup.status().tag_id;
      for (const auto& tag : result->tags) {
        if (want >= 0 && tag.id != want) continue;
        f.visible = true;
        f.tag_id = tag.id;
        f.centre_x_px = tag.centre_px.x;
        f.centre_y_px = tag.centre_px.y;
        f.size_px = tag.size_px;
        break;
      }
      if (r->pickup_active && synced) r->pickup.on_features(f);
      if (config_.trace && r->pickup_active) {
        config_.trace({{"t_s", static_cast<double>(t - start_us_) * 1e-6}, {"mono_s", static_cast<double>(t) * 1e-6},
                       {"robot", id}, {"kind", "detection"},
                       {"frame", result->frame_id}, {"age_ms", static_cast<double>(t - f.capture_us) / 1000.0},
                       {"tags", result->tags.size()}, {"visible", f.visible}, {"x_px", f.centre_x_px},
                       {"y_px", f.centre_y_px}, {"size_px", f.size_px}, {"total_ms", result->timings.total_ms}});
      }
      protocol::Detections d;
      d.frame_id = result->frame_id;
      d.capture_time_us = result->capture_us;
      d.width_px = static_cast<std::uint16_t>(result->width_px);
      d.height_px = static_cast<std::uint16_t>(result->height_px);
      d.detect_ms = static_cast<float>(result->timings.total_ms);
      d.count = static_cast<std::uint8_t>(std::min(result->tags.size(), protocol::kMaxTagsPerFrame));
      for (std::size_t i = 0; i < d.count; ++i) {
        const auto& tag = result->tags[i];
        auto& o = d.tags[i];
        o.id = tag.id;
        for (std::size_t k = 0; k < 4; ++k) {
          o.corners_px[2 * k] = tag.corners_px[k].x;
          o.corners_px[2 * k + 1] = tag.corners_px[k].y;
        }
        o.centre_x_px = tag.centre_px.x;
        o.centre_y_px = tag.centre_px.y;
        o.size_px = tag.size_px;
        o.decision_margin = tag.decision_margin;
      }
      to_operators(id, d);
      ++counters_.detections_sent;
    }
  }
  if (views_) {
    for (auto& view : views_->take()) {
      const protocol::FrameInfo info{view.frame_id, view.capture_us, static_cast<std::uint16_t>(view.width_px),
                                     static_cast<std::uint16_t>(view.height_px)};
      protocol::for_each_fragment(info, view.jpeg,
                                  [&](const protocol::FrameFragment& f) { to_operators(view.robot_id, f); });
      ++counters_.views_sent;
    }
  }
  // Every session is pinged once a ping period, spread over the ticks of that period.
  auto& all = sessions_.all();
  ping_credit_ = std::min(ping_credit_ + static_cast<double>(all.size()) * static_cast<double>(t - last_service_us_) /
                                             static_cast<double>(config_.ping_period_us),
                          static_cast<double>(all.size()));
  last_service_us_ = t;
  for (; ping_credit_ >= 1 && !all.empty(); ping_credit_ -= 1) {
    auto it = all.upper_bound(ping_cursor_);
    if (it == all.end()) {
      it = all.begin();
      ++ping_id_;
    }
    ping_cursor_ = it->first;
    send_to(it->second, protocol::Ping{ping_id_});
  }
  if (t >= next_expire_us_) {
    next_expire_us_ = t + 100'000;
    for (const Session& gone : sessions_.expire(t)) {
      ++counters_.sessions_expired;
      log(std::string(protocol::to_string(gone.role)) + " " + std::to_string(gone.id) + " expired after " +
          std::to_string(config_.session_timeout_us / 1000) + " ms of silence");
      if (gone.role == protocol::PeerRole::robot) {
        if (auto it = robots_.find(gone.id); it != robots_.end() && it->second->pickup_active) {
          it->second->pickup.cancel(t);
          it->second->pickup_active = false;
        }
        to_operators(gone.id, protocol::Event{EventCode::session_expired, "robot session expired"});
      } else if (Session* robot = gone.bound_robot ? sessions_.find(gone.bound_robot) : nullptr) {
        // The robot stops by itself when teleop goes quiet; tell it anyway, so it stops at once.
        send_to(*robot, protocol::Stop{protocol::CommandSource::teleop, 0, 0, t});
      }
      addresses_.erase(gone.id);
    }
  }
  keep(service_us_, static_cast<double>(now() - t));
}

void ServerNode::ibvs_tick() {
  const std::int64_t t = now();
  for (auto& [id, r] : robots_) {
    if (!r->pickup_active) {
      if (r->final_status && t < r->final_status_until_us) to_operators(id, *r->final_status);
      continue;
    }
    Session* robot = sessions_.find(id);
    if (robot == nullptr) continue;
    const ibvs::PickupCommand cmd = r->pickup.step(t);
    const ibvs::PickupStatus st = r->pickup.status();
    const bool running = st.phase != ibvs::Phase::done && st.phase != ibvs::Phase::failed && st.phase != ibvs::Phase::idle;
    if (running) {
      ++r->pickup_seq;
      send_to(*robot, protocol::Drive{protocol::CommandSource::pickup, true, config_.pickup_ttl_ms, cmd.linear_mps,
                                      cmd.yaw_rate_radps, cmd.height_rate_mps, r->pickup_seq, t});
      if (cmd.grasp && !r->grasp_sent) {
        r->grasp_sent = true;
        r->grasp_acted = false;
        ++r->arm_seq;
        for (int i = 0; i < config_.stop_copies; ++i) {
          send_to(*robot, protocol::Arm{protocol::ArmActionKind::grasp, (std::uint64_t{id} << 32) | r->arm_seq});
        }
        log("robot " + std::to_string(id) + ": grasp");
      } else if (cmd.grasp && !r->grasp_acted) {
        // Until telemetry shows the arms moving, the request is repeated every step (same id: the
        // edge acts once), so a burst that took every copy does not stall the grasp until its time-out.
        send_to(*robot, protocol::Arm{protocol::ArmActionKind::grasp, (std::uint64_t{id} << 32) | r->arm_seq});
      }
      if (cmd.abort_grasp && r->grasp_sent) {
        r->grasp_sent = false;
        ++r->arm_seq;
        for (int i = 0; i < config_.stop_copies; ++i) {
          send_to(*robot, protocol::Arm{protocol::ArmActionKind::release, (std::uint64_t{id} << 32) | r->arm_seq});
        }
      }
    }
    protocol::PickupStatus ps;
    ps.phase = to_wire(st.phase);
    ps.retries = static_cast<std::uint8_t>(std::min(st.retries, 255));
    ps.tag_id = st.tag_id;
    ps.size_px = static_cast<float>(st.size_px);
    ps.target_size_px = static_cast<float>(st.target_size_px);
    ps.error_x_px = static_cast<float>(st.error_x_px);
    ps.error_y_px = static_cast<float>(st.error_y_px);
    ps.lambda_per_s = static_cast<float>(st.lambda_used);
    ps.elapsed_s = static_cast<float>(st.elapsed_s);
    ps.round_trip_ms = static_cast<float>(robot->clock.smoothed_rtt_us()) / 1000.0F;
    ps.reason = st.reason;
    if (!std::isfinite(ps.size_px)) ps.size_px = 0;
    to_operators(id, ps);
    if (st.phase == ibvs::Phase::done || st.phase == ibvs::Phase::failed) {
      r->final_status = ps;
      r->final_status_until_us = t + kFinalStatusRepeatUs;
    }
    if (config_.trace) {
      config_.trace({{"t_s", static_cast<double>(t - start_us_) * 1e-6}, {"mono_s", static_cast<double>(t) * 1e-6},
                     {"robot", id}, {"kind", "step"},
                     {"phase", ibvs::to_string(st.phase)}, {"reason", st.reason}, {"size_px", st.size_px},
                     {"x_px", st.centre_x_px}, {"y_px", st.centre_y_px}, {"linear_mps", cmd.linear_mps},
                     {"yaw_rate_radps", cmd.yaw_rate_radps}, {"height_rate_mps", cmd.height_rate_mps},
                     {"grasp", cmd.grasp}, {"lambda", st.lambda_used}, {"delay_s", st.delay_s},
                     {"target_speed_mps", st.target_speed_mps}, {"frames", r->frames},
                     {"frames_evicted", r->assembler.stats().evicted_incomplete},
                     {"fragments_outdated", r->assembler.stats().outdated},
                     {"clock_offset_ms", static_cast<double>(robot->clock.offset_us()) / 1000.0},
                     {"min_rtt_ms", static_cast<double>(robot->clock.min_rtt_us()) / 1000.0}});
    }
    if (st.phase != r->last_phase) {
      log("robot " + std::to_string(id) + ": pickup phase " + ibvs::to_string(st.phase) + " (" + st.reason + ")");
      r->last_phase = st.phase;
    }
    if (st.phase == ibvs::Phase::done) {
      ++counters_.pickups_done;
      keep(pickup_times_s_, static_cast<double>(t - r->pickup_started_us) * 1e-6);
      r->pickup_active = false;
      ++r->pickup_seq;
      for (int i = 0; i < config_.stop_copies; ++i) {
        send_to(*robot, protocol::Stop{protocol::CommandSource::pickup, static_cast<std::uint8_t>(i), r->pickup_seq, t});
      }
      to_operators(id, protocol::Event{EventCode::pickup_succeeded, "box grasped"});
    } else if (st.phase == ibvs::Phase::failed) {
      ++counters_.pickups_failed;
      end_pickup(id, *r, st.reason, EventCode::pickup_failed);
    }
  }
}

nlohmann::json ServerNode::report() const {
  nlohmann::json rejected = nlohmann::json::object();
  for (std::size_t i = 1; i < protocol::kRejectReasons; ++i) {
    const auto n = endpoint_->receiver().rejects()[i];
    if (n) rejected[protocol::to_string(static_cast<protocol::Reject>(i))] = n;
  }
  nlohmann::json detectors = nlohmann::json::object();
  for (const auto& [id, r] : robots_) {
    if (!r->detector) continue;
    const auto s = r->detector->stats();
    detectors[std::to_string(id)] = {{"frames", r->frames},     {"submitted", s.submitted},
                                     {"before_detector_ready", r->frames_before_detector},
                                     {"dropped", s.dropped},    {"processed", s.processed},
                                     {"decode_errors", s.decode_errors},
                                     {"priority_applied", r->detector->priority_applied()}};
  }
  const char* net_priority_text = "normal";
  if (config_.net_priority == vision::NetPriority::realtime) {
    net_priority_text = !net_priority_applied_ ? "realtime not applied"
                        : *net_priority_applied_ ? "realtime" : "realtime refused";
  }
  const auto& c = counters_;
  return {{"program", "fogbot-server"},
          {"run_s", static_cast<double>(now() - start_us_) * 1e-6},
          {"sessions", {{"open", sessions_.size()}, {"expired", c.sessions_expired}, {"hellos", c.hellos}, {"refused", c.not_allowed}}},
          {"datagrams",
           {{"received", endpoint_->receiver().accepted()},
            {"rejected", rejected},
            {"sent", endpoint_->sent()},
            {"send_errors", endpoint_->send_errors()},
            {"unregistered", c.unregistered}}},
          {"relay",
           {{"to_robot", c.relayed_to_robot},
            {"to_operator", c.relayed_to_operator},
            {"unsynced_drives_dropped", c.unsynced_drives},
            {"no_robot", c.no_robot},
            {"net_priority", net_priority_text},
            {"handling_us", summary(relay_us_)},
            {"frame_handoff_us", summary(frame_us_)},
            {"service_tick_us", summary(service_us_)}}},
          {"vision",
           {{"frames_completed", c.frames_completed},
            {"detections_sent", c.detections_sent},
            {"views_sent", c.views_sent},
            {"worker_priority", vision::to_string(config_.worker_priority)},
            {"detect_ms", summary(detect_ms_)},
            {"total_ms", summary(total_ms_)},
            {"queue_ms", summary(queue_ms_)},
            {"per_robot", detectors}}},
          {"pickups",
           {{"started", c.pickups_started},
            {"done", c.pickups_done},
            {"failed", c.pickups_failed},
            {"cancelled", c.pickups_cancelled},
            {"time_s", summary(pickup_times_s_)}}}};
}

}  // namespace fogbot::server
