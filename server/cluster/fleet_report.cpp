// FleetLink::report(): the "cluster" section of fogbot-server's report (docs/fleet.md).
#include <algorithm>
#include <string>

#include "common/percentiles_json.hpp"
#include "server/cluster/fleet_link.hpp"

namespace fogbot::server::cluster {
namespace {

nlohmann::json summary(const ReportSamples& samples) {
  using stats::Stat;
  return stats::to_json(stats::summarize(samples.values()), {Stat::median, Stat::p90, Stat::p99, Stat::max});
}

nlohmann::json figures(const KvFigures& f, std::int64_t now_us) {
  const std::int64_t failing_now_us = f.failing_since_us >= 0 ? now_us - f.failing_since_us : 0;
  return {{"ok", f.ok},
          {"not_found", f.not_found},
          {"conflict", f.conflict},
          {"failed", f.failed},
          {"refused", f.refused},
          {"call_us", summary(f.call_us)},
          {"seen_us", summary(f.seen_us)},
          {"longest_failing_ms", std::max(f.longest_failing_us, failing_now_us) / 1000},
          {"last_error", f.last_error}};
}

template <typename Array, typename Name>
nlohmann::json nonzero(const Array& counts, Name name) {
  nlohmann::json out = nlohmann::json::object();
  for (std::size_t i = 0; i < counts.size(); ++i) {
    if (counts[i] != 0) out[name(i)] = counts[i];
  }
  return out;
}

}  // namespace

nlohmann::json FleetLink::report() const {
  const NatsLinkStats link = link_->stats();
  nlohmann::json subjects = nlohmann::json::object();
  for (std::size_t i = 0; i < kSubjectKinds; ++i) {
    subjects[to_string(static_cast<SubjectKind>(i))] = {{"published", link.published[i]},
                                                        {"publish_dropped", link.publish_dropped[i]},
                                                        {"received", link.received[i]},
                                                        {"receive_dropped", link.receive_dropped[i]}};
  }
  nlohmann::json slow = nlohmann::json::array();
  for (const SlowKvOp& op : measured_.slow) {
    slow.push_back({{"t_s", op.t_s}, {"bucket", op.bucket}, {"op", op.kind}, {"status", op.status}, {"seen_us", op.seen_us}});
  }
  nlohmann::json peers = nlohmann::json::object();
  const std::int64_t now_us = host_.now_us();
  for (const std::uint32_t id : keys_.ids_of(protocol::PeerRole::server)) {
    const protocol::ClockSync* clock = clocks_.clock(id);
    if (clock == nullptr) continue;
    const auto heard = clocks_.last_heard_us(id);
    peers[std::to_string(id)] = {{"synced", clock->valid()},
                                 {"offset_us", clock->offset_us()},
                                 {"rtt_us", clock->smoothed_rtt_us()},
                                 {"heard_age_ms", heard ? (now_us - *heard) / 1000 : -1}};
  }
  const AttachCounters& a = registry_.counters();
  const CheckpointCounters& c = checkpoints_.counters();
  const RemoteRoutesCounters& r = routes_.counters();
  const RelayCounters& relay = host_.relay.counters();
  return {
      {"node_id", node_id_},
      {"prefix", config_.prefix},
      {"connected", link.connected},
      {"connected_server", link.connected_url},
      {"disconnects", link.disconnects},
      {"reconnects", link.reconnects},
      {"buckets_ready", link.buckets_ready},
      {"subjects", subjects},
      {"publish_errors", link.publish_errors},
      {"envelopes",
       {{"accepted", receiver_.accepted()},
        {"rejected", nonzero(receiver_.rejects(), [](std::size_t i) { return protocol::to_string(static_cast<protocol::Reject>(i)); })},
        {"subject_mismatch", measured_.subject_mismatch}}},
      {"kv",
       {{"queued", link.kv_queued},
        {"replaced_latest_wins", link.kv_replaced},
        {"refused_queue_full", link.kv_refused},
        {"attach_writes", figures(measured_.writes[0], now_us)},
        {"attach_reads", figures(measured_.reads[0], now_us)},
        {"pickup_writes", figures(measured_.writes[1], now_us)},
        {"pickup_reads", figures(measured_.reads[1], now_us)},
        {"slow_ops", slow},
        {"watch_updates", link.watch_updates},
        {"watch_dropped", link.watch_dropped},
        {"watch_restarts", link.watch_restarts},
        {"records_rejected", nonzero(measured_.record_rejects, [](std::size_t i) { return to_string(static_cast<RecordReject>(i)); })},
        {"bad_keys", measured_.bad_keys},
        {"wrong_records", measured_.wrong_record}}},
      {"attach",
       {{"records_known", registry_.records().size()},
        {"writes", a.writes_started},
        {"won", a.won},
        {"conflicts", a.conflicts},
        {"failures", a.failures},
        {"lost", a.lost},
        {"refused_hellos", a.refused_hellos},
        {"superseded_robots", measured_.superseded},
        {"relay_moved_sent", measured_.relay_moved_sent}}},
      {"checkpoints",
       {{"written", c.written},
        {"erased", c.erased},
        {"read", c.read},
        {"resumed", c.resumed},
        {"not_resumed", nonzero(c.refused, [](std::size_t i) { return to_string(static_cast<ResumeRefusal>(i)); })},
        {"unreadable", measured_.checkpoints_unreadable},
        {"encode_failed", measured_.encode_failed},
        {"restore_failed", measured_.restore_failed},
        {"last_restore_error", measured_.last_restore_error},
        {"adopt_refused", measured_.adopt_refused}}},
      {"routes",
       {{"down", nonzero(r.down, [](std::size_t i) { return to_string(static_cast<DownVerdict>(i)); })},
        {"up_delivered", r.up_delivered},
        {"up_from_other_node", r.up_from_other_node},
        {"up_not_robot_traffic", r.up_not_robot_traffic},
        {"remote_operators", routes_.remote_operators()},
        {"remote_operators_gone", r.remote_operators_gone},
        {"to_cluster_down", relay.to_cluster_down},
        {"to_cluster_up", relay.to_cluster_up},
        {"remote_commands", relay.remote_commands},
        {"robots_released", relay.robots_released}}},
      {"node_clocks", {{"peers", peers}, {"clock_restarts", clocks_.clock_restarts()}}},
  };
}

}  // namespace fogbot::server::cluster
