#include "server/server_node.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iostream>
#include <stdexcept>
#include <string>

#include "protocol/codec.hpp"
#include "protocol/frame_assembly.hpp"
#include "server/server_trace.hpp"

namespace fogbot::server {
namespace {

constexpr std::int64_t kServiceTickUs = 5'000;

void log(const std::string& line) { std::cerr << "fogbot-server: " << line << std::endl; }

SourceKey source_key(const transport::udp::endpoint& from) {
  SourceKey key;
  key.port = from.port();
  const auto address = from.address();
  if (address.is_v4()) {
    const auto bytes = address.to_v4().to_bytes();
    std::copy(bytes.begin(), bytes.end(), key.address.begin());
  } else {
    const auto bytes = address.to_v6().to_bytes();
    std::copy(bytes.begin(), bytes.end(), key.address.begin());
    key.v6 = true;
  }
  return key;
}

const ServerConfig& validated(const ServerConfig& config) {
  validate(config);
  return config;
}

// A view's capture time on our clock; 0 means "none" on the wire (docs/protocol.md), so a time that
// happens to be 0 is sent as 1 us.
std::int64_t view_capture_time(std::int64_t server_time_us) { return server_time_us == 0 ? 1 : server_time_us; }

}  // namespace

ServerNode::ServerNode(transport::asio::io_context& io, const ServerConfig& config, const protocol::Keyring& keys,
                       AccessList acl)
    : config_(validated(config)),
      keys_(keys),
      relay_(relay_config(config_), keys, std::move(acl)),
      policer_(policer_config(config_)),
      views_(config_.view ? std::make_unique<ViewEncoder>(config_.view_width_px, 60, config_.worker_priority) : nullptr),
      cameras_(config_.detector, config_.worker_priority, views_.get(), config_.view_rate_hz),
      local_list_(cluster::FleetListConfig{}),
      service_tick_(io, kServiceTickUs, [this](std::int64_t now_us) { on_service_tick(now_us); }),
      cloud_tick_(io, static_cast<std::int64_t>(1e6 / config_.pickup.rate_hz),
                  [this](std::int64_t now_us) { on_cloud_tick(now_us); }) {
  const std::int64_t table_start = transport::now_us();
  decode_table_ = vision::hold_decode_table(config_.detector);
  const std::int64_t table_ms = (transport::now_us() - table_start) / 1000;
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config_.listen, keys, config_.server_id,
      // A rejected datagram is counted by the endpoint's receiver and never reaches the relay.
      [this](const protocol::Packet& p, const transport::udp::endpoint& from) { on_packet(p, from); });
  if (config_.policer.enabled) {
    endpoint_->set_gate([this](std::span<const std::uint8_t> datagram, const transport::udp::endpoint& from) {
      return police(datagram, from);
    });
  }
  start_us_ = transport::now_us();
  for (const std::uint32_t id : keys.ids_of(protocol::PeerRole::robot)) known_robots_.insert(id);
  if (config_.cluster) {
    const bool offloading = config_.offload.mode != detect::OffloadMode::never;
    fleet_ = std::make_unique<cluster::FleetLink>(
        io, config_.server_id, *config_.cluster, keys,
        cluster::FleetHost{relay_, outbox_, [this] { flush(); },
                           [this](std::uint32_t robot_id) { return export_robot(robot_id); },
                           [this](const RobotCheckpoint& checkpoint, std::int64_t delta_us) {
                             return adopt_checkpoint(checkpoint, delta_us);
                           },
                           [] { return transport::now_us(); },
                           [] { return static_cast<std::int64_t>(transport::wall_us()); },
                           offloading ? std::function<void(std::span<const std::uint8_t>)>(
                                            [this](std::span<const std::uint8_t> bytes) {
                                              cameras_.on_detect_reply(bytes, transport::now_us());
                                            })
                                      : std::function<void(std::span<const std::uint8_t>)>()});
    if (offloading) {
      // Job ids start at the wall clock in microseconds: a restarted node's are never its earlier ones.
      cameras_.enable_offload(config_.offload, config_.server_id, *keys.find(config_.server_id),
                              static_cast<std::uint64_t>(transport::wall_us()),
                              [this](std::vector<std::uint8_t> bytes) { return fleet_->publish_detect_job(std::move(bytes)); });
      log("detection offload " + std::string(detect::to_string(config_.offload.mode)) + " to the workers on " +
          detect::jobs_subject(config_.cluster->prefix) + ", deadline " +
          std::to_string(config_.offload.deadline_us / 1000) + " ms");
    }
    std::string servers;
    for (const std::string& url : config_.cluster->servers) servers += (servers.empty() ? "" : ",") + url;
    log("relay node " + std::to_string(config_.server_id) + " of fleet '" + config_.cluster->prefix + "' on NATS " +
        servers);
  }
  log("listening on " + transport::to_string(endpoint_->local_endpoint()) + " with " + std::to_string(keys.size()) +
      " peer keys; IBVS at " + std::to_string(config_.pickup.rate_hz) + " Hz; workers at " +
      vision::to_string(config_.worker_priority) + " priority; " + config_.detector.family + " decode table built in " +
      std::to_string(table_ms) + " ms");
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
  service_tick_.stop();
  cloud_tick_.stop();
  if (fleet_) fleet_->shutdown();
  endpoint_->close();
}

void ServerNode::flush() {
  if (fleet_ && !outbox_.cluster.empty()) fleet_->publish(outbox_.cluster, transport::now_us());
  for (const Outgoing& out : outbox_.messages) {
    const auto* key = keys_.find(out.peer_id);
    const auto it = addresses_.find(out.peer_id);
    if (key != nullptr && it != addresses_.end()) endpoint_->send(it->second, *key, out.message);
  }
  for (const std::string& line : outbox_.log) log(line);
  for (const std::uint32_t id : outbox_.forgotten) {
    addresses_.erase(id);
    if (fleet_) fleet_->on_forgotten(id);
  }
  outbox_.clear();
}

bool ServerNode::police(std::span<const std::uint8_t> datagram, const transport::udp::endpoint& from) {
  // The header's type byte, unauthenticated: it only picks the bucket (a forged type buys a flood
  // no more than that bucket's rate).
  const std::uint8_t type = protocol::peek_type(datagram);
  const IngressPolicer::Decision decision = policer_.admit(source_key(from), type, transport::now_us());
  if (decision.log) {
    log("policing " + transport::to_string(from) + ": " + to_string(decision.verdict) +
        " (datagrams beyond its rate are dropped before authentication; logged once per source, every drop is in "
        "the report's policer)");
  }
  return decision.pass();
}

void ServerNode::on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from) {
  // The datagram the policer passed last is this one, and it was authenticated: its source is this peer.
  const std::optional<protocol::PeerRole> role = keys_.role_of(packet.header.sender_id);
  policer_.authenticated_last(role == protocol::PeerRole::robot ? PeerClass::robot : PeerClass::operator_console);
  const std::int64_t now_us = transport::now_us();
  const std::uint32_t id = packet.header.sender_id;
  if (const auto* hello = std::get_if<protocol::Hello>(&packet.message)) {
    on_hello(id, *hello, from, now_us);
    return;
  }
  if (const auto* request = std::get_if<protocol::ListRequest>(&packet.message)) {
    on_list_request(id, *request, from, now_us);
    return;
  }
  // The address text is formatted only when a peer's address changes (NAT rebinding), not per datagram.
  const auto known = addresses_.find(id);
  const bool moved = known == addresses_.end() || known->second != from;
  std::optional<PeerAddress> moved_to;
  if (moved) moved_to.emplace(PeerAddress{transport::to_string(from)});
  const Delivery delivery = relay_.on_datagram(packet, moved_to ? &*moved_to : nullptr, now_us, outbox_);
  if (delivery == Delivery::unregistered) return;
  if (moved) addresses_[id] = from;
  if (delivery == Delivery::camera_fragment) {
    const auto& fragment = std::get<protocol::FrameFragment>(packet.message);
    const FrameIngest ingest =
        cameras_.on_fragment(id, fragment, packet.header.send_time_us, now_us, [&] { return relay_.has_operators(id); });
    if (ingest != FrameIngest::incomplete) ++measured_.frames_completed;
    if (ingest == FrameIngest::submitted) measured_.frame_us.add(static_cast<double>(transport::now_us() - now_us));
    return;
  }
  flush();
  if (std::holds_alternative<protocol::CameraInfo>(packet.message)) {
    if (const camera::RobotCamera* camera = relay_.robot_camera(id)) cameras_.set_camera(id, camera->model);
  }
  if (std::holds_alternative<protocol::Drive>(packet.message) || std::holds_alternative<protocol::Stop>(packet.message)) {
    measured_.relay_us.add(static_cast<double>(transport::now_us() - now_us));
  } else if (const auto* telemetry = std::get_if<protocol::Telemetry>(&packet.message); telemetry && fleet_) {
    fleet_->on_robot_telemetry(id, *telemetry, now_us);
  }
}

void ServerNode::on_hello(std::uint32_t id, const protocol::Hello& hello, const transport::udp::endpoint& from,
                          std::int64_t now_us) {
  addresses_[id] = from;  // the answer goes where the hello came from, accepted or not
  const bool robot = fleet_ && hello.role == protocol::PeerRole::robot;
  // A hello of an attachment older than the fleet's record is not answered: the robot is attached
  // elsewhere, or this is a late copy of an earlier hello.
  if (robot && !fleet_->admit_robot_hello(id, hello)) return;
  relay_.on_hello(id, hello, PeerAddress{transport::to_string(from)}, now_us, outbox_);
  if (robot) {
    const Session* session = relay_.sessions().find(id);
    if (session != nullptr && session->role == protocol::PeerRole::robot) fleet_->on_robot_attached(id, hello, now_us);
  }
  flush();
}

void ServerNode::on_list_request(std::uint32_t id, const protocol::ListRequest& request,
                                 const transport::udp::endpoint& from, std::int64_t now_us) {
  const protocol::Key* key = keys_.find(id);
  if (key == nullptr || keys_.role_of(id) != protocol::PeerRole::operator_console) return;
  if (fleet_) {
    endpoint_->send(from, *key, fleet_->list(request, id, now_us));
    return;
  }
  const AccessList& acl = relay_.sessions().access_list();
  endpoint_->send(from, *key,
                  local_list_.page(request,
                                   cluster::FleetView{config_.server_id, &relay_.sessions(), &known_robots_, nullptr,
                                                      [&](std::uint32_t robot_id) { return acl.allows(id, robot_id); }},
                                   now_us));
}

void ServerNode::on_service_tick(std::int64_t now_us) {
  cameras_.take_results([&](std::uint32_t robot_id, const vision::DetectionResult& result) {
    measured_.detect_ms.add(result.timings.detect_ms);
    measured_.total_ms.add(result.timings.total_ms);
    measured_.queue_ms.add(result.timings.queue_ms);
    const DetectionUse use = relay_.on_detection(robot_id, result, now_us, outbox_);
    if (config_.trace && use.pickup_active) {
      config_.trace(detection_record(TraceClock{start_us_, now_us}, robot_id, result, use.features));
    }
  });
  flush();
  if (views_) {
    for (const ViewFrame& view : views_->take()) {
      // The view carries its capture time on our clock (0 before the robot's clock is synced), which
      // the operator's clock sync with us converts to its own: the console's age since taken.
      const Session* robot = relay_.sessions().find(view.robot_id);
      const std::int64_t capture_us =
          robot != nullptr && robot->clock.valid() ? view_capture_time(robot->clock.to_local(view.capture_us)) : 0;
      const protocol::FrameInfo info{view.frame_id, capture_us, static_cast<std::uint16_t>(view.width_px),
                                     static_cast<std::uint16_t>(view.height_px)};
      protocol::for_each_fragment(info, view.jpeg, [&](const protocol::FrameFragment& fragment) {
        relay_.to_operators(view.robot_id, fragment, outbox_);
      });
      flush();  // the fragments view view.jpeg
      ++measured_.views_sent;
    }
  }
  cameras_.on_service_tick(
      now_us, [&](std::uint32_t robot_id, const protocol::CameraFeedback& feedback) { outbox_.send(robot_id, feedback); },
      [&](std::uint32_t robot_id, std::int64_t capture_us) -> std::optional<std::int64_t> {
        const Session* robot = relay_.sessions().find(robot_id);
        if (robot == nullptr || !robot->clock.valid()) return std::nullopt;
        return robot->clock.to_local(capture_us);
      });
  relay_.on_service_tick(now_us, outbox_);
  flush();
  if (fleet_) fleet_->on_service_tick(now_us);
  measured_.service_us.add(static_cast<double>(transport::now_us() - now_us));
}

void ServerNode::on_cloud_tick(std::int64_t now_us) {
  const std::vector<StepRecord>& steps = relay_.on_cloud_tick(now_us, outbox_);
  flush();
  if (fleet_) fleet_->on_cloud_tick(now_us);
  if (!config_.trace) return;
  for (const StepRecord& step : steps) {
    config_.trace(step_record(TraceClock{start_us_, now_us}, step, cameras_.counts(step.robot_id)));
  }
}

nlohmann::json ServerNode::report() const {
  DatagramCounts datagrams{endpoint_->receiver().accepted(), endpoint_->sent(), endpoint_->send_errors(),
                           endpoint_->receiver().rejects()};
  nlohmann::json report = server_report(ServerReportInput{
      .run_s = static_cast<double>(transport::now_us() - start_us_) * 1e-6,
      .relay = relay_,
      .datagrams = datagrams,
      .measured = measured_,
      .cameras = cameras_.report(),
      .streams = cameras_.streams(),
      .net_priority = net_priority_text(config_.net_priority, net_priority_applied_),
      .worker_priority = config_.worker_priority,
      .policer = &policer_,
  });
  if (fleet_) report["cluster"] = fleet_->report();
  if (auto offload = cameras_.offload_report(transport::now_us())) report["detect_offload"] = std::move(*offload);
  return report;
}

RobotCloudState ServerNode::export_robot(std::uint32_t robot_id) const {
  RobotCloudState state = relay_.export_robot(robot_id);
  state.roi = cameras_.tracking_state(robot_id);
  return state;
}

bool ServerNode::adopt_robot(const RobotCloudState& state) {
  bool adopted = relay_.adopt_robot(state);
  auto learn = [&](const Session& session) {
    try {
      addresses_[session.id] = transport::parse_endpoint(session.address.text);
    } catch (const std::invalid_argument&) {
      adopted = false;
    }
  };
  if (state.route.robot) learn(*state.route.robot);
  for (const OperatorRoute& op : state.route.operators) learn(op.session);
  if (state.camera) cameras_.set_camera(state.robot_id, state.camera->model);
  cameras_.restore_tracking(state.robot_id, state.roi);
  return adopted;
}

bool ServerNode::adopt_checkpoint(const RobotCheckpoint& checkpoint, std::int64_t delta_us) {
  RobotCheckpoint moved = checkpoint;
  if (!shift_times(moved, delta_us)) return false;
  relay_.adopt_checkpoint(moved, 0);
  cameras_.restore_tracking(moved.robot_id, moved.roi);
  return true;
}

}  // namespace fogbot::server
