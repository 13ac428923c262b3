#include "server/cluster/node_clocks.hpp"

#include <cstdlib>
#include <stdexcept>

namespace fogbot::server::cluster {

NodeClocks::NodeClocks(std::uint32_t own_node, const std::vector<std::uint32_t>& peers, std::int64_t ping_period_us)
    : period_us_(ping_period_us) {
  if (ping_period_us <= 0) throw std::invalid_argument("node ping period must be > 0");
  if (own_node == 0) throw std::invalid_argument("own_node must be > 0");
  for (const std::uint32_t id : peers) {
    if (id != own_node && id != 0) peers_.try_emplace(id);
  }
}

void NodeClocks::on_tick(std::int64_t now_us, std::vector<NodePing>& out) {
  if (next_ping_us_ && now_us < *next_ping_us_) return;
  std::int64_t next = next_ping_us_ ? *next_ping_us_ + period_us_ : now_us + period_us_;
  if (next <= now_us) next = now_us + period_us_;  // after a stall: a period from now, not a burst
  next_ping_us_ = next;
  ++ping_id_;
  for (const auto& [id, peer] : peers_) out.push_back(NodePing{id, protocol::Ping{ping_id_}});
}

protocol::Pong NodeClocks::answer(const protocol::Ping& ping, std::int64_t ping_send_time_us, std::int64_t now_us) const {
  return protocol::Pong{ping.ping_id, ping_send_time_us, now_us};
}

bool NodeClocks::on_pong(std::uint32_t node_id, const protocol::Pong& pong, std::int64_t pong_send_time_us,
                         std::int64_t now_us) {
  const auto it = peers_.find(node_id);
  if (it == peers_.end()) return false;
  Peer& peer = it->second;
  peer.last_heard_us = now_us;
  // NTP's offset of this one sample: ((t1 - t0) + (t2 - t3)) / 2.
  const std::int64_t sample_offset = ((pong.ping_recv_time_us - pong.ping_send_time_us) + (pong_send_time_us - now_us)) / 2;
  if (peer.clock.valid() && std::llabs(sample_offset - peer.clock.offset_us()) > kClockJumpUs) {
    peer.clock = protocol::ClockSync{};
    ++clock_restarts_;
  }
  return peer.clock.add(pong.ping_send_time_us, pong.ping_recv_time_us, pong_send_time_us, now_us);
}

void NodeClocks::heard(std::uint32_t node_id, std::int64_t now_us) {
  if (const auto it = peers_.find(node_id); it != peers_.end()) it->second.last_heard_us = now_us;
}

const protocol::ClockSync* NodeClocks::clock(std::uint32_t node_id) const {
  const auto it = peers_.find(node_id);
  return it == peers_.end() ? nullptr : &it->second.clock;
}

std::optional<std::int64_t> NodeClocks::offset_us(std::uint32_t node_id) const {
  const protocol::ClockSync* c = clock(node_id);
  if (c == nullptr || !c->valid()) return std::nullopt;
  return c->offset_us();
}

std::optional<std::int64_t> NodeClocks::last_heard_us(std::uint32_t node_id) const {
  const auto it = peers_.find(node_id);
  return it == peers_.end() ? std::nullopt : it->second.last_heard_us;
}

}  // namespace fogbot::server::cluster
