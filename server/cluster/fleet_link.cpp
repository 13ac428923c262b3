#include "server/cluster/fleet_link.hpp"

#include <stdexcept>
#include <type_traits>
#include <variant>

#include "server/detect/detect_job.hpp"

namespace fogbot::server::cluster {
namespace {

constexpr std::int64_t kSlowTickUs = 100'000;  // expiry, retries and subscriptions: 10 Hz is enough

const protocol::Key& own_key_of(const protocol::Keyring& keys, std::uint32_t node_id) {
  const protocol::Key* key = keys.find(node_id);
  if (key == nullptr || keys.role_of(node_id) != protocol::PeerRole::server) {
    throw std::invalid_argument("cluster mode needs this node's own key: a key file of id " + std::to_string(node_id) +
                                " and role server (fogbot-keygen --id " + std::to_string(node_id) +
                                " --role server) in the key directory");
  }
  return *key;
}

std::size_t bucket_index(Bucket bucket) { return static_cast<std::size_t>(bucket); }

}  // namespace

FleetLink::FleetLink(boost::asio::io_context& io, std::uint32_t node_id, const ClusterConfig& config,
                     const protocol::Keyring& keys, FleetHost host)
    : node_id_(node_id),
      config_((config.validate(), config)),
      keys_(keys),
      own_key_(own_key_of(keys, node_id)),
      host_(std::move(host)),
      registry_(node_id, AttachRegistryConfig{}),
      routes_(RemoteRoutesConfig{config.remote_operator_timeout_us, 1'000'000, 4096}),
      clocks_(node_id, keys.ids_of(protocol::PeerRole::server), config.node_ping_period_us),
      fleet_list_(FleetListConfig{1'000'000, config.health_stale_us, 4096}),
      checkpoints_(CheckpointPolicyConfig{config.checkpoint_fresh_us, 2'000'000}),
      receiver_(keys),
      sequencer_(node_id, static_cast<std::uint64_t>(host_.wall_now_us())),
      envelope_buffer_(protocol::kMaxEnvelopeBytes) {
  for (const std::uint32_t id : keys.ids_of(protocol::PeerRole::robot)) known_robots_.insert(id);
  measured_.start_us = host_.now_us();
  NatsLinkConfig link;
  link.servers = config.servers;
  link.name = "fogbot-server " + std::to_string(node_id);
  link.reconnect_wait_ms = config.reconnect_wait_ms;
  link.reconnect_buffer_bytes = config.reconnect_buffer_bytes;
  link.kv_timeout_ms = config.kv_timeout_ms;
  link.replicas = config.replicas;
  link.attach_bucket = attach_bucket(config.prefix);
  link.pickup_bucket = pickup_bucket(config.prefix);
  link.publish_queue = config.publish_queue;
  link.inbound_queue = config.inbound_queue;
  link.kv_queue = config.kv_queue;
  link_ = std::make_unique<NatsLink>(
      io, link,
      NatsLinkHandlers{[this](const Subscription& on, std::span<const std::uint8_t> bytes) { on_message(on, bytes); },
                       [this](KvResult result) { on_kv(std::move(result)); },
                       [this](const KvEntry& entry) { on_watch(entry); }});
  sync_subscriptions();
}

FleetLink::~FleetLink() { shutdown(); }

void FleetLink::shutdown() { link_->stop(); }

bool FleetLink::admit_robot_hello(std::uint32_t robot_id, const protocol::Hello& hello) {
  return registry_.admits(robot_id, hello.epoch);
}

void FleetLink::on_robot_attached(std::uint32_t robot_id, const protocol::Hello& hello, std::int64_t now_us) {
  registry_.on_attached(robot_id, hello.epoch, now_us);
  attached_epoch_[robot_id] = hello.epoch;
  if (checkpoints_.on_attached(robot_id, hello.epoch, now_us)) {
    KvRequest read{Bucket::pickup, KvOpKind::get, robot_key(robot_id), {}, 0, robot_id, now_us};
    if (!link_->kv(std::move(read))) {
      ++measured_.reads[bucket_index(Bucket::pickup)].refused;
      checkpoints_.on_read(robot_id, std::nullopt, host_.wall_now_us(), now_us);
    }
  }
  subscriptions_dirty_ = true;
  pump(now_us);  // the record and the `down` subscription go out now, not at the next tick
}

void FleetLink::on_robot_telemetry(std::uint32_t robot_id, const protocol::Telemetry& telemetry, std::int64_t now_us) {
  const std::optional<SignedRecord> record =
      checkpoints_.on_telemetry(robot_id, telemetry.pickup_active, host_.relay.pickup_active(robot_id), now_us);
  if (!record) return;
  const std::int64_t shift = checkpoint_shift_us(clocks_.offset_us(record->node_id), *record, now_us, host_.wall_now_us());
  const CheckpointDecode decoded = decode_checkpoint(record->payload);
  if (!decoded.checkpoint || decoded.checkpoint->robot_id != robot_id) {
    ++measured_.restore_failed;
    measured_.last_restore_error = decoded.checkpoint ? "robot_id" : decoded.field;
    return;
  }
  // The route is not in a checkpoint: the robot and its operators are where they are now.
  if (!host_.adopt_checkpoint(*decoded.checkpoint, shift)) {
    ++measured_.adopt_refused;
    return;
  }
  host_.outbox.log.push_back("robot " + std::to_string(robot_id) + ": pickup resumed from node " +
                             std::to_string(record->node_id) + "'s checkpoint (times moved by " +
                             std::to_string(shift) + " us)");
  host_.flush();
}

void FleetLink::publish(const std::vector<ClusterOutgoing>& messages, std::int64_t now_us) {
  for (const ClusterOutgoing& m : messages) {
    if (m.route == ClusterRoute::down) {
      send(SubjectKind::robot_down, robot_down_subject(config_.prefix, m.robot_id), m.robot_id, m.peer_id, m.message, now_us);
    } else {
      send(SubjectKind::robot_up, robot_up_subject(config_.prefix, m.robot_id), m.robot_id, 0, m.message, now_us);
    }
  }
}

void FleetLink::on_forgotten(std::uint32_t peer_id) {
  if (!attached_epoch_.contains(peer_id)) {
    subscriptions_dirty_ = true;  // an operator: its robot's `up` subscription may end
    return;
  }
  // The robot's session here ended (expired or released): this node no longer speaks for it.
  attached_epoch_.erase(peer_id);
  registry_.on_detached(peer_id);
  routes_.forget_robot(peer_id);
  checkpoints_.on_left(peer_id);
  subscriptions_dirty_ = true;
}

void FleetLink::send(SubjectKind kind, const std::string& subject, std::uint32_t robot_id, std::uint32_t peer_id,
                     const protocol::Message& message, std::int64_t now_us) {
  const std::size_t length =
      protocol::encode_envelope(sequencer_.next(now_us), robot_id, peer_id, message, own_key_, envelope_buffer_);
  if (length == 0) return;  // no fogbot message is larger than an envelope: a programming error
  link_->publish(subject, std::vector<std::uint8_t>(envelope_buffer_.begin(), envelope_buffer_.begin() + static_cast<std::ptrdiff_t>(length)), kind);
}

bool FleetLink::robot_here(std::uint32_t robot_id) const {
  const Session* s = host_.relay.sessions().find(robot_id);
  return s != nullptr && s->role == protocol::PeerRole::robot && registry_.attached_here(robot_id);
}

bool FleetLink::publish_detect_job(std::vector<std::uint8_t> bytes) {
  return link_->publish(detect::jobs_subject(config_.prefix), std::move(bytes), SubjectKind::detect);
}

void FleetLink::on_message(const Subscription& on, std::span<const std::uint8_t> bytes) {
  const std::int64_t now_us = host_.now_us();
  if (on.kind == SubjectKind::detect) {
    // Not an envelope: a worker's reply, signed with this node's key, checked by its owner.
    if (host_.on_detect_reply) host_.on_detect_reply(bytes);
    return;
  }
  const protocol::EnvelopeResult result = receiver_.accept(bytes);
  if (!result.ok()) return;  // counted by reason in the receiver
  const protocol::Envelope& e = result.envelope;
  if (e.header.sender_id == node_id_) return;
  clocks_.heard(e.header.sender_id, now_us);
  if ((on.kind == SubjectKind::robot_down || on.kind == SubjectKind::robot_up) && e.robot_id != on.id) {
    ++measured_.subject_mismatch;  // signed by a node, but about another robot than its subject's
    return;
  }
  switch (on.kind) {
    case SubjectKind::robot_down: on_down(e, now_us); break;
    case SubjectKind::robot_up: on_up(e); break;
    case SubjectKind::detect: break;  // handled above
    case SubjectKind::node:
      if (const auto* ping = std::get_if<protocol::Ping>(&e.message)) {
        send(SubjectKind::node, node_subject(config_.prefix, e.header.sender_id), 0, 0,
             clocks_.answer(*ping, e.header.send_time_us, now_us), now_us);
      } else if (const auto* pong = std::get_if<protocol::Pong>(&e.message)) {
        clocks_.on_pong(e.header.sender_id, *pong, e.header.send_time_us, now_us);
      }
      break;
    case SubjectKind::health:
      if (const auto* page = std::get_if<protocol::RobotList>(&e.message)) {
        fleet_list_.on_summary(e.header.sender_id, *page, now_us);
      }
      break;
  }
  // A message changes no record; only who watches a robot (a down envelope) may have changed.
  apply_watch_changes();
  host_.flush();
}

void FleetLink::on_down(const protocol::Envelope& e, std::int64_t now_us) {
  const DownVerdict verdict = routes_.on_down(e.robot_id, e.peer_id, e.header.sender_id, e.message, robot_here(e.robot_id), now_us);
  if (verdict != DownVerdict::command) return;
  static const protocol::ClockSync kUnsynced;
  const protocol::ClockSync* clock = clocks_.clock(e.header.sender_id);
  host_.relay.on_remote_command(e.peer_id, e.robot_id, e.message, clock ? *clock : kUnsynced, now_us, host_.outbox);
  host_.flush();
}

void FleetLink::on_up(const protocol::Envelope& e) {
  if (!routes_.accept_up(e.header.sender_id, registry_.node_of(e.robot_id), e.message)) return;
  // Only this node's operators: to_operators would also send it up again if the robot were
  // watched from here, and only a robot attached here is.
  host_.relay.sessions().for_each_operator_of(e.robot_id, [&](const Session& op) { host_.outbox.send(op.id, e.message); });
  host_.flush();  // a camera fragment views the NATS message's bytes
}

void FleetLink::pump(std::int64_t now_us) {
  for (const std::uint32_t robot_id : registry_.take_superseded()) {
    // Another node holds a newer attachment: stop acting for the robot at once, say nothing to it.
    ++measured_.superseded;
    host_.relay.release_robot(robot_id, now_us, host_.outbox);
    on_forgotten(robot_id);
  }
  for (const NodeMove& move : registry_.take_moves()) {
    routes_.announce_soon(move.robot_id);
    if (move.from_node == 0) continue;  // first seen: nothing moved
    const protocol::Event moved{protocol::EventCode::relay_moved,
                                "robot " + std::to_string(move.robot_id) + " is now on node " + std::to_string(move.to_node)};
    host_.relay.sessions().for_each_operator_of(move.robot_id, [&](const Session& op) {
      host_.outbox.send(op.id, moved);
      ++measured_.relay_moved_sent;
    });
    subscriptions_dirty_ = true;
  }
  for (const AttachWrite& write : registry_.due_writes(now_us)) {
    const std::uint64_t tag = next_tag_++;
    KvRequest request{Bucket::attach, write.create ? KvOpKind::create : KvOpKind::update, robot_key(write.robot_id),
                      signed_value(RecordKind::attach, write.robot_id, write.epoch, now_us, {}), write.revision, tag, now_us};
    if (link_->kv(std::move(request))) {
      writes_in_flight_.emplace(tag, write);
    } else {
      ++measured_.writes[bucket_index(Bucket::attach)].refused;
      registry_.on_write_failed(write, now_us);
    }
  }
  apply_watch_changes();
  if (subscriptions_dirty_) sync_subscriptions();
  host_.flush();
}

void FleetLink::apply_watch_changes() {
  for (const auto& [robot_id, watched] : routes_.take_watch_changes()) host_.relay.set_remote_operators(robot_id, watched);
}

void FleetLink::sync_subscriptions() {
  subscriptions_dirty_ = false;
  std::set<Subscription> wanted{{SubjectKind::node, node_id_}, {SubjectKind::health, 0}};
  if (host_.on_detect_reply) wanted.insert({SubjectKind::detect, node_id_});
  for (const auto& [robot_id, epoch] : attached_epoch_) {
    if (robot_here(robot_id)) wanted.insert({SubjectKind::robot_down, robot_id});
  }
  for (const auto& [id, s] : host_.relay.sessions().all()) {
    if (s.role == protocol::PeerRole::operator_console && s.bound_robot != 0) wanted.insert({SubjectKind::robot_up, s.bound_robot});
  }
  const SubscriptionChange change = diff_subscriptions(held_, wanted);
  auto subject = [&](const Subscription& sub) {
    switch (sub.kind) {
      case SubjectKind::robot_down: return robot_down_subject(config_.prefix, sub.id);
      case SubjectKind::robot_up: return robot_up_subject(config_.prefix, sub.id);
      case SubjectKind::node: return node_subject(config_.prefix, sub.id);
      case SubjectKind::health: return health_wildcard(config_.prefix);
      case SubjectKind::detect: return detect::reply_subject(config_.prefix, sub.id);
    }
    return std::string();
  };
  for (const Subscription& sub : change.unsubscribe) link_->unsubscribe(subject(sub));
  for (const Subscription& sub : change.subscribe) link_->subscribe(subject(sub), sub);
  held_ = std::move(wanted);
}

void FleetLink::on_service_tick(std::int64_t now_us) {
  pings_.clear();
  clocks_.on_tick(now_us, pings_);
  for (const NodePing& p : pings_) send(SubjectKind::node, node_subject(config_.prefix, p.node_id), 0, 0, p.ping, now_us);
  if (now_us < next_slow_tick_us_) return;
  next_slow_tick_us_ = now_us + kSlowTickUs;
  for (const RemoteOperator& gone : routes_.expire(now_us)) host_.relay.on_remote_operator_gone(gone.operator_id, gone.robot_id, now_us, host_.outbox);
  checkpoints_.expire(now_us);
  fleet_list_.expire(now_us);
  // This node's operators of robots attached elsewhere, announced to the robots' nodes.
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bound;
  for (const auto& [id, s] : host_.relay.sessions().all()) {
    if (s.role == protocol::PeerRole::operator_console && s.bound_robot != 0 && !robot_here(s.bound_robot)) {
      bound.emplace_back(s.bound_robot, id);
    }
  }
  for (const auto& [robot_id, operator_id] : routes_.due_interest(bound, now_us)) {
    send(SubjectKind::robot_down, robot_down_subject(config_.prefix, robot_id), robot_id, operator_id,
         protocol::Hello{protocol::PeerRole::operator_console, robot_id, "", 0}, now_us);
  }
  if (now_us >= next_health_us_) {
    next_health_us_ = now_us + config_.health_period_us;
    for (const protocol::RobotList& page : fleet_list_.summary(host_.relay.sessions(), ++summary_id_, now_us)) {
      send(SubjectKind::health, health_subject(config_.prefix, node_id_), 0, 0, page, now_us);
    }
  }
  subscriptions_dirty_ = true;  // operators come and go without telling the fleet
  pump(now_us);
}

protocol::RobotList FleetLink::list(const protocol::ListRequest& request, std::uint32_t operator_id,
                                    std::int64_t now_us) const {
  std::map<std::uint32_t, std::uint32_t> recorded;
  for (const auto& [robot_id, record] : registry_.records()) recorded.emplace(robot_id, record.node_id);
  const AccessList& acl = host_.relay.sessions().access_list();
  return fleet_list_.page(request,
                          FleetView{node_id_, &host_.relay.sessions(), &known_robots_, &recorded,
                                    [&](std::uint32_t robot_id) { return acl.allows(operator_id, robot_id); }},
                          now_us);
}

std::vector<std::uint8_t> FleetLink::signed_value(RecordKind kind, std::uint32_t robot_id, std::uint64_t epoch,
                                                  std::int64_t now_us, std::vector<std::uint8_t> payload) const {
  return encode_record(SignedRecord{kind, node_id_, robot_id, epoch, host_.wall_now_us(), now_us, std::move(payload)},
                       own_key_);
}

}  // namespace fogbot::server::cluster
