#include "console/foxglove/foxglove_server.hpp"

#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>

#include <array>
#include <chrono>
#include <optional>
#include <span>
#include <string_view>

namespace fogbot::console {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using error_code = boost::system::error_code;

constexpr auto kHandshakeTimeout = std::chrono::seconds(10);
constexpr auto kStallCheckPeriod = std::chrono::milliseconds(250);
constexpr std::size_t kMaxClientMessageBytes = 64 * 1024;  // a subscribe of every channel is < 1 KiB
constexpr std::size_t kMaxHandshaking = 4;                 // connections not yet upgraded
// The kernel's send buffer of a client socket, fixed instead of auto-tuned (up to 4 MiB on Linux):
// what a client has not read then waits in its ClientQueue, where the drop policy applies, rather
// than in megabytes of kernel buffer. 64 KiB is over a second of the whole session at 200 ms of
// round trip (the stream is about 50 KB/s).
constexpr int kSendBufferBytes = 64 * 1024;

std::int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace

// One TCP connection: the HTTP upgrade, then the WebSocket's read loop and write pump. Its
// asynchronous handlers hold it alive; the server holds it while it is open. Once detached (the
// server closed it) it no longer calls the server.
class FoxgloveServer::Connection : public std::enable_shared_from_this<Connection> {
 public:
  Connection(tcp::socket socket, FoxgloveServer* server) : ws_(std::move(socket)), server_(server) {}

  void start() {
    beast::get_lowest_layer(ws_).expires_after(kHandshakeTimeout);
    http::async_read(ws_.next_layer(), buffer_, request_,
                     [self = shared_from_this()](error_code ec, std::size_t) { self->on_request(ec); });
  }

  /// Writes the next queued frame unless a write is under way.
  void pump() {
    if (!open_ || writing_ || !server_) return;
    auto frame = server_->hub_.begin_write(*id_, now_us());
    if (!frame) return;
    writing_ = true;
    // The hub may forget this client (stall) while the write is under way: the write keeps its own
    // copy of what it sends.
    writing_frame_ = std::move(*frame);
    ws_.text(writing_frame_.text);
    const std::array<asio::const_buffer, 2> buffers{
        asio::buffer(writing_frame_.header.data(), writing_frame_.text ? 0 : writing_frame_.header.size()),
        asio::buffer(*writing_frame_.payload)};
    ws_.async_write(buffers, [self = shared_from_this()](error_code ec, std::size_t) { self->on_written(ec); });
  }

  /// The server lets go of this connection: no more calls into it, and the socket is closed.
  void detach() {
    server_ = nullptr;
    shut();
  }

  /// The hub's id of this client, once its upgrade was accepted.
  [[nodiscard]] std::optional<FoxgloveClientId> id() const { return id_; }

 private:
  void on_request(error_code ec) {
    if (ec || !server_) return finish();
    if (!websocket::is_upgrade(request_)) return refuse(http::status::bad_request, "expected a WebSocket upgrade");
    const auto offered = request_[http::field::sec_websocket_protocol];
    const auto subprotocol = choose_subprotocol(std::string_view(offered.data(), offered.size()));
    if (!subprotocol) {
      return refuse(http::status::bad_request, "offer the subprotocol foxglove.websocket.v1 or foxglove.sdk.v1");
    }
    id_ = server_->hub_.connect();
    if (!id_) return refuse(http::status::service_unavailable, "too many Foxglove clients");
    server_->clients_[*id_] = this;
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [chosen = std::string(*subprotocol)](websocket::response_type& response) {
          response.set(http::field::sec_websocket_protocol, chosen);
          response.set(http::field::server, "fogbot-console");
        }));
    ws_.read_message_max(kMaxClientMessageBytes);
    ws_.async_accept(request_, [self = shared_from_this()](error_code accept_ec) { self->on_accepted(accept_ec); });
  }

  void refuse(http::status status, const std::string& reason) {
    if (server_) ++server_->handshakes_refused_;
    refusal_.emplace(status, request_.version());
    refusal_->set(http::field::content_type, "text/plain");
    refusal_->body() = reason + "\n";
    refusal_->keep_alive(false);
    refusal_->prepare_payload();
    beast::get_lowest_layer(ws_).expires_after(kHandshakeTimeout);
    http::async_write(ws_.next_layer(), *refusal_,
                      [self = shared_from_this()](error_code, std::size_t) { self->finish(); });
  }

  void on_accepted(error_code ec) {
    if (ec || !server_) return finish();
    open_ = true;
    buffer_.consume(buffer_.size());
    pump();
    read();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(error_code ec) {
    if (ec || !server_) return finish();
    const auto data = buffer_.cdata();
    const std::span<const std::uint8_t> bytes(static_cast<const std::uint8_t*>(data.data()), data.size());
    if (ws_.got_text()) {
      server_->hub_.on_text(*id_, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    } else if (const auto published = server_->hub_.on_binary(*id_, bytes)) {
      if (server_->on_publish_) server_->on_publish_(*published);
    }
    buffer_.consume(buffer_.size());
    if (!server_) return;  // the publish handler closed the server
    pump();  // a reply (status) may have been queued
    read();
  }

  void on_written(error_code ec) {
    writing_ = false;
    writing_frame_.payload.reset();
    if (!server_) return;
    server_->hub_.end_write(*id_);
    if (ec) return finish();
    pump();
  }

  // The connection ended from this side or the peer's: the server forgets it, the socket closes
  // (which ends any operation still under way with an error, and so back here, once).
  void finish() {
    if (finished_) return;
    finished_ = true;
    if (server_) server_->forget(this);
    server_ = nullptr;
    shut();
  }

  void shut() {
    open_ = false;
    error_code ignored;
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ignored);
    beast::get_lowest_layer(ws_).socket().close(ignored);
  }

 private:
  websocket::stream<beast::tcp_stream> ws_;
  FoxgloveServer* server_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  std::optional<http::response<http::string_body>> refusal_;
  std::optional<FoxgloveClientId> id_;
  OutgoingFrame writing_frame_;  // the frame of the write under way
  bool open_ = false;
  bool writing_ = false;
  bool finished_ = false;
};

FoxgloveServer::FoxgloveServer(asio::io_context& io, const tcp::endpoint& listen, FoxgloveHubConfig config,
                               PublishHandler on_publish)
    : hub_(std::move(config)), on_publish_(std::move(on_publish)), acceptor_(io), stall_timer_(io) {
  acceptor_.open(listen.protocol());
  acceptor_.set_option(asio::socket_base::reuse_address(true));
  acceptor_.bind(listen);
  acceptor_.listen(asio::socket_base::max_listen_connections);
  local_ = acceptor_.local_endpoint();
  accept();
  watch_stalls();
}

FoxgloveServer::~FoxgloveServer() { close(); }

void FoxgloveServer::close() {
  if (closed_) return;
  closed_ = true;
  error_code ignored;
  acceptor_.close(ignored);
  stall_timer_.cancel();
  for (auto& [raw, connection] : connections_) {
    if (const auto id = connection->id()) hub_.disconnect(*id);
    connection->detach();
  }
  connections_.clear();
  clients_.clear();
}

void FoxgloveServer::accept() {
  acceptor_.async_accept([this](error_code ec, tcp::socket socket) {
    if (closed_ || ec == asio::error::operation_aborted) return;
    if (!ec) {
      error_code ignored;
      socket.set_option(asio::socket_base::send_buffer_size(kSendBufferBytes), ignored);
      socket.set_option(tcp::no_delay(true), ignored);
      if (connections_.size() - clients_.size() >= kMaxHandshaking) {
        ++handshakes_refused_;  // closed unanswered: too many connections still in their handshake
      } else {
        auto connection = std::make_shared<Connection>(std::move(socket), this);
        connections_.emplace(connection.get(), connection);
        connection->start();
      }
    }
    accept();
  });
}

void FoxgloveServer::watch_stalls() {
  stall_timer_.expires_after(kStallCheckPeriod);
  stall_timer_.async_wait([this](error_code ec) {
    if (ec || closed_) return;
    for (const FoxgloveClientId id : hub_.stalled(now_us())) {
      const auto it = clients_.find(id);
      if (it == clients_.end()) continue;
      Connection* connection = it->second;
      hub_.disconnect(id);
      clients_.erase(it);
      const auto held = connections_.find(connection);
      if (held != connections_.end()) {
        const std::shared_ptr<Connection> keep = held->second;
        connections_.erase(held);
        keep->detach();
      }
    }
    watch_stalls();
  });
}

void FoxgloveServer::forget(Connection* connection) {
  if (const auto id = connection->id()) {
    hub_.disconnect(*id);
    clients_.erase(*id);
  }
  connections_.erase(connection);
}

bool FoxgloveServer::takes(SessionChannel channel) const { return !closed_ && hub_.subscribed(channel); }

void FoxgloveServer::take(SessionChannel channel, std::uint64_t time_ns, const std::shared_ptr<const std::string>& json) {
  if (closed_) return;
  hub_.publish(channel, time_ns, json);
  for (auto& [id, connection] : clients_) connection->pump();
}

nlohmann::json FoxgloveServer::report() const {
  const FoxgloveHubCounters& c = hub_.counters();
  return {{"listen", local_.address().to_string() + ":" + std::to_string(local_.port())},
          {"clients", hub_.clients()},
          {"clients_accepted", c.clients_accepted},
          {"clients_refused", c.clients_refused},
          {"handshakes_refused", handshakes_refused_},
          {"clients_stalled", c.clients_stalled},
          {"bad_requests", c.bad_requests},
          {"messages_published", c.messages_published},
          {"frames_queued", c.frames_queued},
          {"images_dropped", hub_.images_dropped()},
          {"telemetry_dropped", hub_.telemetry_dropped()},
          {"publishes_received", c.publishes_received}};
}

}  // namespace fogbot::console
