#include "console/list_app.hpp"

#include <ostream>

namespace fogbot::console {
namespace {

constexpr std::int64_t kTickUs = 20'000;

const char* refusal_name(protocol::HelloResult result) { return protocol::to_string(result); }

ListQueryConfig query_config(const ConsoleConfig& config) {
  ListQueryConfig query;
  query.nodes = config.nodes.size();
  query.answer_timeout_us = config.session.silence_us;
  return query;
}

protocol::Hello list_hello(const ConsoleConfig& config) {
  // Robot id 0: an operator bound to no robot, which may only ask for the list.
  return protocol::Hello{protocol::PeerRole::operator_console, 0, "list-" + std::to_string(config.key.id)};
}

ListPage page_of(const protocol::RobotList& list) {
  ListPage page{list.request_id, list.first, list.total, {}};
  for (std::size_t i = 0; i < list.count && i < list.entries.size(); ++i) {
    const protocol::RobotListEntry& e = list.entries[i];
    page.rows.push_back(RobotRow{e.robot_id, e.node_id, protocol::to_string(e.state), e.rtt_ms, e.heard_age_ms});
  }
  return page;
}

}  // namespace

ListApp::ListApp(transport::asio::io_context& io, const ConsoleConfig& config, std::ostream& out, std::ostream& err)
    : config_(config),
      out_(out),
      err_(err),
      query_(query_config(config_), static_cast<std::uint32_t>(transport::wall_us()), transport::now_us()),
      session_(config_.session, list_hello(config_), transport::now_us()) {
  for (const transport::RelayNode& n : config_.nodes) keys_.add(n.id, protocol::PeerRole::server, config_.key.key);
  endpoint_ = std::make_unique<transport::Endpoint>(
      io, config_.bind, keys_, config_.key.id,
      [this](const protocol::Packet& p, const transport::udp::endpoint& from) { on_packet(p, from); });
  err_ << "fogbot-console: listing the robots via relay node(s) " << transport::to_string(config_.nodes) << "\n";
  tick_.emplace(io, kTickUs, [this](std::int64_t t) { tick(t); });
}

void ListApp::shutdown() { finish(1); }

void ListApp::finish(int status) {
  status_ = status;
  stopped_ = true;
  if (tick_) tick_->stop();
  endpoint_->close();
}

void ListApp::send(const protocol::Message& message) { endpoint_->send(node().address, config_.key.key, message); }

void ListApp::on_packet(const protocol::Packet& packet, const transport::udp::endpoint& from) {
  if (packet.header.sender_id != node().id || from != node().address) return;  // a node we left
  const std::int64_t t = transport::now_us();
  query_.on_heard(t);
  session_.on_datagram(t);
  if (const auto* ack = std::get_if<protocol::HelloAck>(&packet.message)) {
    session_.on_hello_ack(*ack);
    query_.on_hello_result(ack->result == protocol::HelloResult::accepted, refusal_name(ack->result), t);
  } else if (const auto* ping = std::get_if<protocol::Ping>(&packet.message)) {
    send(protocol::Pong{ping->ping_id, packet.header.send_time_us, t});
  } else if (const auto* pong = std::get_if<protocol::Pong>(&packet.message)) {
    session_.on_pong(*pong, packet.header.send_time_us, t);
  } else if (const auto* list = std::get_if<protocol::RobotList>(&packet.message)) {
    query_.on_page(page_of(*list), t);
  }
}

void ListApp::tick(std::int64_t t) {
  if (stopped_) return;
  const ListStep step = query_.tick(t);
  if (step.done) {
    out_ << format_robot_table(query_.rows()) << std::flush;
    finish(0);
    return;
  }
  if (step.gave_up) {
    for (const NodeFailure& f : query_.failures()) {
      err_ << "fogbot-console: relay node " << config_.nodes[f.index].id << " at "
           << transport::to_string(config_.nodes[f.index].address) << ": " << f.why << "\n";
    }
    err_ << "fogbot-console: no relay node answered the list request\n";
    finish(1);
    return;
  }
  if (step.move_to) session_.move_to(list_hello(config_), t);
  const protocol::SessionKeeper::Due due = session_.tick(t);
  if (due.hello) send(*due.hello);
  if (due.ping) send(*due.ping);
  if (step.request) send(protocol::ListRequest{step.request->request_id, step.request->first});
}

}  // namespace fogbot::console
