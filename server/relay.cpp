#include "server/relay.hpp"

#include <optional>
#include <stdexcept>
#include <type_traits>
#include <variant>

#include "server/detection_mapping.hpp"
#include "server/robot_camera_config.hpp"

namespace fogbot::server {
namespace {

using protocol::CommandSource;
using protocol::EventCode;

constexpr std::int64_t kExpiryCheckPeriodUs = 100'000;

}  // namespace

void RelayConfig::validate() const {
  if (max_sessions == 0 || max_sessions > 100000) throw std::invalid_argument("max_sessions must be 1..100000");
  if (session_timeout_us < 100'000) throw std::invalid_argument("session_timeout_us must be at least 100 ms");
  if (ping_period_us <= 0) throw std::invalid_argument("ping_period_us must be > 0");
  pickup.validate();
}

Relay::Relay(const RelayConfig& config, const protocol::Keyring& keys, AccessList acl)
    : config_((config.validate(), config)),
      sessions_(keys, std::move(acl), config.max_sessions, config.session_timeout_us),
      pings_(config.ping_period_us) {}

void Relay::on_hello(std::uint32_t id, const protocol::Hello& hello, const PeerAddress& from, std::int64_t now_us,
                     Outbox& out) {
  ++counters_.hellos;
  const bool known = sessions_.find(id) != nullptr;
  const auto result = sessions_.hello(id, hello, from, now_us);
  protocol::HelloAck ack{result, 0, static_cast<std::uint32_t>(config_.session_timeout_us / 1000)};
  if (result == protocol::HelloResult::accepted) {
    const Session* s = sessions_.find(id);
    ack.peer_id = s->bound_robot;
    if (!known) {
      out.log.push_back(std::string(protocol::to_string(s->role)) + " " + std::to_string(id) + " registered from " +
                        from.text + (s->bound_robot ? " to drive robot " + std::to_string(s->bound_robot) : ""));
    }
  } else {
    ++counters_.not_allowed;
    if (const auto index = static_cast<std::size_t>(result); index < counters_.refused_by_result.size()) {
      ++counters_.refused_by_result[index];
    }
  }
  out.send(id, ack);
}

Delivery Relay::on_datagram(const protocol::Packet& packet, const PeerAddress* moved_to, std::int64_t now_us,
                            Outbox& out) {
  const std::uint32_t id = packet.header.sender_id;
  Session* session = moved_to ? sessions_.heard(id, *moved_to, now_us) : sessions_.heard(id, now_us);
  if (session == nullptr) {
    ++counters_.unregistered;  // authenticated, but no hello yet: ask for one by ignoring it
    return Delivery::unregistered;
  }
  if (const auto* ping = std::get_if<protocol::Ping>(&packet.message)) {
    out.send(id, protocol::Pong{ping->ping_id, packet.header.send_time_us, now_us});
  } else if (const auto* pong = std::get_if<protocol::Pong>(&packet.message)) {
    session->clock.add(pong->ping_send_time_us, pong->ping_recv_time_us, packet.header.send_time_us, now_us);
    if (session->role == protocol::PeerRole::robot) pickup_of(id).on_round_trip(session->clock.smoothed_rtt_us());
  } else if (session->role == protocol::PeerRole::operator_console) {
    from_operator(OperatorView{session->id, session->bound_robot, session->clock, false, session}, packet.message, now_us, out);
  } else if (std::holds_alternative<protocol::FrameFragment>(packet.message)) {
    return Delivery::camera_fragment;
  } else {
    from_robot(*session, packet.message, now_us, out);
  }
  return Delivery::handled;
}

void Relay::on_remote_command(std::uint32_t operator_id, std::uint32_t robot_id, const protocol::Message& message,
                              const protocol::ClockSync& origin_clock, std::int64_t now_us, Outbox& out) {
  ++counters_.remote_commands;
  from_operator(OperatorView{operator_id, robot_id, origin_clock, true}, message, now_us, out);
}

void Relay::from_operator(const OperatorView& op, const protocol::Message& message, std::int64_t now_us, Outbox& out) {
  const Session* robot = op.robot_id ? sessions_.find(op.robot_id) : nullptr;
  // Cluster mode: a local operator's robot attached to another node gets the command over the
  // fleet, its origin time in this node's clock; the robot's node judges it as its own operator's.
  // A remote operator's command is never sent on again.
  const bool elsewhere = config_.cluster && !op.remote && robot == nullptr && op.robot_id != 0;
  // Origin times are rewritten into the server's clock so that the edge can judge their age end to end.
  auto to_server_clock = [&](std::int64_t origin) { return op.clock.valid() ? op.clock.to_local(origin) : now_us; };
  std::visit(
      [&](auto m) {
        using M = std::decay_t<decltype(m)>;
        if constexpr (std::is_same_v<M, protocol::Drive>) {
          if (!op.clock.valid()) {
            ++counters_.unsynced_drives;  // its age cannot be judged: never forward it
            return;
          }
          m.source = CommandSource::teleop;  // an operator can only ever speak for teleop
          m.origin_time_us = to_server_clock(m.origin_time_us);
        } else if constexpr (std::is_same_v<M, protocol::Stop>) {
          m.source = CommandSource::teleop;
          m.origin_time_us = to_server_clock(m.origin_time_us);
        } else if constexpr (std::is_same_v<M, protocol::EStop> || std::is_same_v<M, protocol::EStopRelease>) {
          m.origin_time_us = to_server_clock(m.origin_time_us);
          if constexpr (std::is_same_v<M, protocol::EStop>) {
            // The pickup ends before the e-stop is forwarded: its Stops and cancel reach the robot first.
            if (auto it = pickups_.find(op.robot_id); it != pickups_.end()) {
              it->second.end(now_us, "e-stop", EventCode::pickup_failed, pickup_out_);
              deliver(op.robot_id, out);
            }
          }
        } else if constexpr (std::is_same_v<M, protocol::Mode>) {
          if (m.mode == protocol::ModeKind::start_pickup) {
            if (robot == nullptr) {
              if (elsewhere) send_to_cluster(op, m, out);  // the robot's node runs its pickup
              return;
            }
            // Copies of one request share origin_seq: only the first starts (or restarts) a pickup.
            auto& last = last_mode_seq_[op.id];
            if (m.origin_seq != last) {
              last = m.origin_seq;
              ++counters_.pickups_started;
              pickup_of(op.robot_id).start(now_us, m.origin_seq, m.tag_id, pickup_out_);
              deliver(op.robot_id, out);
              // The robot must learn of the new pickup even if only one operator copy got here: the
              // first is forwarded as several copies (the edge acts on one).
              for (int i = 1; i < config_.pickup.stop_copies; ++i) out.send(robot->id, m);
            }
          } else if (auto it = pickups_.find(op.robot_id); it != pickups_.end() && it->second.active()) {
            last_mode_seq_[op.id] = m.origin_seq;
            ++counters_.pickups_cancelled;
            it->second.end(now_us, "cancelled by the operator", EventCode::info, pickup_out_);
            deliver(op.robot_id, out);
          }
        } else if constexpr (!std::is_same_v<M, protocol::Arm>) {
          return;  // operators send nothing else the robot needs
        }
        constexpr bool teleop = std::is_same_v<M, protocol::Drive> || std::is_same_v<M, protocol::Stop>;
        if (robot == nullptr) {
          if (elsewhere) {
            send_to_cluster(op, m, out);
            if (teleop) op.session->sent_teleop = true;  // elsewhere: a local operator
          } else {
            ++counters_.no_robot;
          }
          return;
        }
        out.send(robot->id, m);
        ++counters_.relayed_to_robot;
        if constexpr (teleop) {
          if (op.session != nullptr) {
            op.session->sent_teleop = true;
          } else if (remote_drivers_.size() < kMaxRemoteDrivers) {
            remote_drivers_.insert({op.robot_id, op.id});
          }
        }
      },
      message);
}

void Relay::send_to_cluster(const OperatorView& op, protocol::Message message, Outbox& out) {
  out.cluster.push_back(ClusterOutgoing{ClusterRoute::down, op.robot_id, op.id, std::move(message)});
  ++counters_.to_cluster_down;
}

void Relay::on_remote_operator_gone(std::uint32_t operator_id, std::uint32_t robot_id, std::int64_t now_us,
                                    Outbox& out) {
  // As for a local operator: only one that drove gets its robot stopped (docs/fleet.md).
  if (remote_drivers_.erase({robot_id, operator_id}) == 0) return;
  if (sessions_.find(robot_id) != nullptr) out.send(robot_id, protocol::Stop{CommandSource::teleop, 0, 0, now_us});
}

void Relay::set_remote_operators(std::uint32_t robot_id, bool watched) {
  if (watched) {
    remote_watched_.insert(robot_id);
  } else {
    remote_watched_.erase(robot_id);
  }
}

bool Relay::release_robot(std::uint32_t robot_id, std::int64_t /*now_us*/, Outbox& out) {
  // The pickup goes with the session: no stop, no cancel, no final status from here (the robot
  // obeys its new node, which may resume the pickup from its checkpoint).
  pickups_.erase(robot_id);
  resumed_without_camera_.erase(robot_id);
  remote_watched_.erase(robot_id);
  if (!sessions_.remove(robot_id)) return false;
  ++counters_.robots_released;
  out.log.push_back("robot " + std::to_string(robot_id) + " is attached to another relay node: its session here ended");
  out.forgotten.push_back(robot_id);
  return true;
}

bool Relay::pickup_active(std::uint32_t robot_id) const {
  const auto it = pickups_.find(robot_id);
  return it != pickups_.end() && it->second.active();
}

void Relay::from_robot(Session& robot, const protocol::Message& message, std::int64_t now_us, Outbox& out) {
  if (const auto* tel = std::get_if<protocol::Telemetry>(&message)) {
    to_operators(robot.id, *tel, out);
    std::optional<std::int64_t> on_server_clock;
    if (robot.clock.valid()) on_server_clock = robot.clock.to_local(tel->robot_time_us);
    pickup_of(robot.id).on_telemetry(*tel, on_server_clock, now_us);
  } else if (const auto* info = std::get_if<protocol::CameraInfo>(&message)) {
    on_camera_info(robot, *info, out);
  } else if (const auto* ev = std::get_if<protocol::Event>(&message)) {
    if (ev->code == EventCode::pickup_cancelled_by_operator) {
      if (pickup_of(robot.id).on_operator_drove(now_us, pickup_out_)) ++counters_.pickups_cancelled;
      deliver(robot.id, out);
    }
    to_operators(robot.id, *ev, out);
  }
}

DetectionUse Relay::on_detection(std::uint32_t robot_id, const vision::DetectionResult& result, std::int64_t now_us,
                                 Outbox& out) {
  static const protocol::ClockSync kUnsynced;
  PickupSession& pickup = pickup_of(robot_id);
  const Session* robot = sessions_.find(robot_id);
  const protocol::ClockSync& clock = robot ? robot->clock : kUnsynced;
  const PickupSessionConfig& pickup_config = pickup.config();
  DetectionUse use{target_features(result, pickup.target_tag_id(), clock, now_us, pickup_config.camera,
                                   pickup_config.controller.normal_min_edge_difference),
                   pickup.active()};
  // Without clock sync the capture time cannot be placed on the server's clock: the controller would
  // take an old frame for a fresh one.
  if (clock.valid()) pickup.on_features(use.features);
  to_operators(robot_id, operator_detections(result), out);
  ++counters_.detections_sent;
  return use;
}

const std::vector<StepRecord>& Relay::on_cloud_tick(std::int64_t now_us, Outbox& out) {
  steps_.clear();
  for (auto& [id, pickup] : pickups_) {
    const Session* robot = sessions_.find(id);
    if (pickup.active() && robot == nullptr) continue;
    const PickupStep step = pickup.step(now_us, robot ? robot->clock.smoothed_rtt_us() : 0, pickup_out_);
    deliver(id, out);
    if (!step.stepped) continue;
    if (step.ended == PickupEnd::done) {
      ++counters_.pickups_done;
      pickup_times_s_.add(step.duration_s);
    } else if (step.ended == PickupEnd::failed) {
      ++counters_.pickups_failed;
    }
    steps_.push_back(StepRecord{id, step, robot->clock.offset_us(), robot->clock.min_rtt_us()});
  }
  return steps_;
}

void Relay::on_service_tick(std::int64_t now_us, Outbox& out) {
  pings_.on_tick(now_us, sessions_.all(), out);
  if (now_us >= next_expire_us_) {
    next_expire_us_ = now_us + kExpiryCheckPeriodUs;
    expire(now_us, out);
  }
}

void Relay::expire(std::int64_t now_us, Outbox& out) {
  for (const Session& gone : sessions_.expire(now_us)) {
    ++counters_.sessions_expired;
    out.log.push_back(std::string(protocol::to_string(gone.role)) + " " + std::to_string(gone.id) + " expired after " +
                      std::to_string(config_.session_timeout_us / 1000) + " ms of silence");
    if (gone.role == protocol::PeerRole::robot) {
      if (auto it = pickups_.find(gone.id); it != pickups_.end()) it->second.on_robot_gone(now_us);
      to_operators(gone.id, protocol::Event{EventCode::session_expired, "robot session expired"}, out);
    } else if (gone.bound_robot != 0 && gone.sent_teleop) {
      // The robot stops by itself when teleop goes quiet; tell it anyway, so it stops at once. Only for
      // an operator that drove: the stop of one that only watched would cancel a pickup on an edge that
      // has had no teleop command yet.
      const protocol::Stop stop{CommandSource::teleop, 0, 0, now_us};
      if (sessions_.find(gone.bound_robot) != nullptr) {
        out.send(gone.bound_robot, stop);
      } else if (config_.cluster) {
        send_to_cluster(OperatorView{gone.id, gone.bound_robot, gone.clock, false}, stop, out);
      }
    }
    out.forgotten.push_back(gone.id);
  }
}

void Relay::to_operators(std::uint32_t robot_id, const protocol::Message& message, Outbox& out) {
  sessions_.for_each_operator_of(robot_id, [&](const Session& op) {
    out.send(op.id, message);
    ++counters_.relayed_to_operator;
  });
  if (remote_watched_.contains(robot_id)) {
    out.cluster.push_back(ClusterOutgoing{ClusterRoute::up, robot_id, 0, message});
    ++counters_.to_cluster_up;
  }
}

void Relay::on_camera_info(const Session& robot, const protocol::CameraInfo& info, Outbox& out) {
  PickupSessionConfig config;
  try {
    config = config_for_camera(config_.pickup, info.camera);
  } catch (const std::invalid_argument& e) {
    // Not acknowledged: the edge keeps asking and reports it, and the robot's pickups keep the
    // configuration they had.
    ++counters_.camera_infos_refused;
    out.log.push_back("robot " + std::to_string(robot.id) + ": camera refused: " + e.what());
    return;
  }
  ++counters_.camera_infos;
  const auto known = cameras_.find(robot.id);
  if (known == cameras_.end() || !(known->second == info.camera)) {
    cameras_.insert_or_assign(robot.id, info.camera);
    PickupSession& pickup = pickup_of(robot.id);
    if (resumed_without_camera_.erase(robot.id) > 0 && pickup.active()) {
      // Resumed from another node's checkpoint before the robot told this one its camera: the
      // pickup was running with the robot's camera there, so it goes on with it from where it is.
      PickupSession rebuilt(robot.id, config);
      rebuilt.restore(pickup.checkpoint());
      pickup = std::move(rebuilt);
    } else if (known == cameras_.end() && pickup.active()) {
      // Started before the robot told this node its camera, on the server's defaults: no box tag
      // (the largest tag in view, which may be one on a wall) and maybe another camera. It starts
      // over with the robot's, from its own start, unless a grasp was already asked for.
      if (pickup.restart_with(config)) {
        out.log.push_back("robot " + std::to_string(robot.id) + ": pickup started over with the robot's camera");
      }
    } else {
      pickup.reconfigure(config);
    }
    out.log.push_back("robot " + std::to_string(robot.id) + " camera: " + camera::describe(info.camera));
  }
  out.send(robot.id, protocol::CameraInfoAck{info.revision});
}

const camera::RobotCamera* Relay::robot_camera(std::uint32_t robot_id) const {
  const auto it = cameras_.find(robot_id);
  return it == cameras_.end() ? nullptr : &it->second;
}

std::map<std::string, std::string> Relay::robot_camera_lines() const {
  std::map<std::string, std::string> lines;
  for (const auto& [id, camera] : cameras_) lines.emplace(std::to_string(id), camera::describe(camera));
  return lines;
}

PickupSession& Relay::pickup_of(std::uint32_t robot_id) {
  if (const auto it = pickups_.find(robot_id); it != pickups_.end()) return it->second;
  const camera::RobotCamera* camera = robot_camera(robot_id);
  return pickups_.try_emplace(robot_id, robot_id, camera ? config_for_camera(config_.pickup, *camera) : config_.pickup)
      .first->second;
}

void Relay::deliver(std::uint32_t robot_id, Outbox& out) {
  if (sessions_.find(robot_id) != nullptr) {
    for (auto& message : pickup_out_.to_robot) out.send(robot_id, std::move(message));
  }
  for (const auto& message : pickup_out_.to_operators) to_operators(robot_id, message, out);
  for (auto& line : pickup_out_.log) out.log.push_back(std::move(line));
  pickup_out_.clear();
}

RobotCloudState Relay::export_robot(std::uint32_t robot_id) const {
  const auto it = pickups_.find(robot_id);
  const camera::RobotCamera* camera = robot_camera(robot_id);
  const PickupSessionConfig config = camera ? config_for_camera(config_.pickup, *camera) : config_.pickup;
  RobotCloudState state{robot_id, {}, it != pickups_.end() ? it->second : PickupSession(robot_id, config), {}, {}};
  if (const Session* robot = sessions_.find(robot_id)) state.route.robot = *robot;
  if (camera) state.camera = *camera;
  sessions_.for_each_operator_of(robot_id, [&](const Session& op) {
    const auto seq = last_mode_seq_.find(op.id);
    state.route.operators.push_back(OperatorRoute{op, seq == last_mode_seq_.end() ? 0 : seq->second});
  });
  return state;
}

bool Relay::adopt_robot(const RobotCloudState& state) {
  if (state.pickup.robot_id() != state.robot_id) return false;
  bool all = true;
  if (state.route.robot) {
    all = state.route.robot->id == state.robot_id && sessions_.adopt(*state.route.robot);
  }
  for (const OperatorRoute& op : state.route.operators) {
    if (op.session.bound_robot == state.robot_id && sessions_.adopt(op.session)) {
      last_mode_seq_[op.session.id] = op.last_mode_seq;
    } else {
      all = false;
    }
  }
  pickups_.insert_or_assign(state.robot_id, state.pickup);  // configured for the robot's camera already
  if (state.camera) cameras_.insert_or_assign(state.robot_id, *state.camera);
  return all;
}

bool Relay::adopt_checkpoint(const RobotCheckpoint& checkpoint, std::int64_t delta_us) {
  RobotCheckpoint moved = checkpoint;
  if (!shift_times(moved, delta_us)) return false;
  const camera::RobotCamera* camera = robot_camera(moved.robot_id);
  PickupSession pickup(moved.robot_id, camera ? config_for_camera(config_.pickup, *camera) : config_.pickup);
  pickup.restore(moved.pickup);
  pickups_.insert_or_assign(moved.robot_id, std::move(pickup));
  if (camera == nullptr) {
    resumed_without_camera_.insert(moved.robot_id);
  } else {
    resumed_without_camera_.erase(moved.robot_id);
  }
  return true;
}

}  // namespace fogbot::server
