#pragma once
// The live Foxglove view's socket side: a WebSocket server (Boost.Beast) on the console's
// io_context, around the FoxgloveHub. It accepts a TCP connection, reads the HTTP upgrade and
// answers with the subprotocol the client offers (foxglove.websocket.v1 or foxglove.sdk.v1); a
// client offering neither, or one over the client limit, gets an HTTP refusal. Then it hands what
// it reads to the hub and writes what the hub queues, one asynchronous write at a time per client.
// Nothing here waits: a client that does not read only fills its own bounded queue (the hub drops
// its images first, then its telemetry) and is closed once one write has been under way for the
// hub's stall time-out (checked every 250 ms). What a client publishes on an accepted channel goes
// to the publish handler.
#include <boost/asio.hpp>

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "console/core/session_sink.hpp"
#include "console/foxglove/foxglove_hub.hpp"

namespace fogbot::console {

class FoxgloveServer final : public SessionSink {
 public:
  using tcp = boost::asio::ip::tcp;
  using PublishHandler = std::function<void(const ClientPublish& message)>;

  /// Validates the hub's configuration (std::invalid_argument) and listens on `listen`
  /// (boost::system::system_error when the address cannot be bound).
  FoxgloveServer(boost::asio::io_context& io, const tcp::endpoint& listen, FoxgloveHubConfig config,
                 PublishHandler on_publish);
  ~FoxgloveServer() override;
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  /// Closes the listener and every connection; later messages are not taken.
  void close();
  [[nodiscard]] tcp::endpoint local_endpoint() const { return local_; }

  [[nodiscard]] bool takes(SessionChannel channel) const override;
  void take(SessionChannel channel, std::uint64_t time_ns, const std::shared_ptr<const std::string>& json) override;

  [[nodiscard]] const FoxgloveHub& hub() const { return hub_; }
  /// Clients, drops and refusals for the console's report.
  [[nodiscard]] nlohmann::json report() const;

 private:
  class Connection;
  friend class Connection;

  void accept();
  void watch_stalls();
  /// A connection ended by itself (peer closed, error): forgets it.
  void forget(Connection* connection);

  FoxgloveHub hub_;
  PublishHandler on_publish_;
  tcp::acceptor acceptor_;
  tcp::endpoint local_;
  boost::asio::steady_timer stall_timer_;
  std::map<Connection*, std::shared_ptr<Connection>> connections_;  // every open one, handshaking too
  std::map<FoxgloveClientId, Connection*> clients_;                  // those past the handshake
  std::uint64_t handshakes_refused_ = 0;  // no Foxglove subprotocol, not an upgrade, or too many
  bool closed_ = false;
};

}  // namespace fogbot::console
