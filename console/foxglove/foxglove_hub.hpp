#pragma once
// The live Foxglove view's state, without sockets: the connected clients, what each subscribed to,
// the channels they advertised to publish on, and each one's bounded queue (ClientQueue). The
// channels are the session channels (session_channels.hpp), advertised with ids 1..9 in table
// order. publish() puts one message into the queue of every client subscribed to its channel, with
// that client's subscription id; the adapter takes frames to write, one at a time per client, and
// closes the clients stalled() names: a write under way for longer than stall_timeout_us.
// A client's bad request is answered with a Status message and counted. Pure: time is an argument.
#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "console/core/session_channels.hpp"
#include "console/foxglove/client_queue.hpp"
#include "console/foxglove/ws_protocol.hpp"

namespace fogbot::console {

struct FoxgloveHubConfig {
  std::string name = "fogbot-console";
  std::map<std::string, std::string> metadata;  // serverInfo's metadata (robot, operator)
  std::string session_id;                        // serverInfo's sessionId (this run's start time)
  /// Schema names a client may advertise to publish on (clientPublish, JSON only); empty: clients
  /// may not publish.
  std::vector<std::string> publish_schemas;
  std::size_t max_clients = 8;
  std::size_t max_subscriptions = 64;   // per client
  std::size_t max_client_channels = 8;  // advertised by one client
  ClientQueueConfig queue;
  std::int64_t stall_timeout_us = 5'000'000;  // a write that takes longer: the client is closed
  /// Throws std::invalid_argument naming the bad field.
  void validate() const;
};

/// What a client published on one of its channels, accepted by its advertised schema.
struct ClientPublish {
  std::string_view topic;
  std::string_view schema_name;
  std::span<const std::uint8_t> payload;  // views the message handed to on_binary()
};

struct FoxgloveHubCounters {
  std::uint64_t clients_accepted = 0;
  std::uint64_t clients_refused = 0;   // over max_clients
  std::uint64_t clients_stalled = 0;   // closed by stalled()
  std::uint64_t bad_requests = 0;      // answered with a Status message
  std::uint64_t messages_published = 0;
  std::uint64_t frames_queued = 0;
  std::uint64_t publishes_received = 0;
  // Drops of clients already gone are added here when they go, so the totals stay whole.
  std::uint64_t images_dropped_closed = 0;
  std::uint64_t telemetry_dropped_closed = 0;
};

using FoxgloveClientId = std::uint32_t;

class FoxgloveHub {
 public:
  /// Validates the configuration.
  explicit FoxgloveHub(FoxgloveHubConfig config);

  /// A client has connected: its serverInfo and advertise are queued. nullopt when max_clients
  /// are connected (counted).
  std::optional<FoxgloveClientId> connect();
  /// A client has gone; its queue and subscriptions are forgotten.
  void disconnect(FoxgloveClientId id);

  /// A text message from a client (subscribe, unsubscribe, advertise, unadvertise).
  void on_text(FoxgloveClientId id, std::string_view text);
  /// A binary message from a client: what it published on an advertised channel, or nullopt (a bad
  /// message is answered and counted).
  std::optional<ClientPublish> on_binary(FoxgloveClientId id, std::span<const std::uint8_t> bytes);

  /// Whether any client is subscribed to the channel (so the caller can skip building it).
  [[nodiscard]] bool subscribed(SessionChannel channel) const;
  /// Queues one message of the channel, stamped time_ns, for every client subscribed to it.
  void publish(SessionChannel channel, std::uint64_t time_ns, const std::shared_ptr<const std::string>& payload);

  /// The next frame to write to the client (see ClientQueue::begin_write); nullopt for an unknown id.
  std::optional<OutgoingFrame> begin_write(FoxgloveClientId id, std::int64_t now_us);
  void end_write(FoxgloveClientId id);
  /// The clients whose write has been under way for longer than stall_timeout_us at now_us; each is
  /// counted once as stalled, and the caller closes them.
  std::vector<FoxgloveClientId> stalled(std::int64_t now_us);

  [[nodiscard]] std::size_t clients() const { return clients_.size(); }
  [[nodiscard]] const FoxgloveHubCounters& counters() const { return counters_; }
  /// Images and telemetry frames dropped for slow clients, those connected and those gone.
  [[nodiscard]] std::uint64_t images_dropped() const;
  [[nodiscard]] std::uint64_t telemetry_dropped() const;
  [[nodiscard]] const FoxgloveHubConfig& config() const { return config_; }
  /// The channel id Advertise gives a session channel.
  static std::uint32_t channel_id(SessionChannel channel) {
    return static_cast<std::uint32_t>(channel_index(channel) + 1);
  }

 private:
  struct Client {
    explicit Client(const ClientQueueConfig& queue_config) : queue(queue_config) {}
    ClientQueue queue;
    std::map<std::uint32_t, SessionChannel> subscriptions;  // subscription id -> channel
    std::map<std::uint32_t, ClientChannel> channels;        // its advertised channels by id
    bool stall_counted = false;
  };
  void subscribe(Client& client, const SubscribeRequest& request);
  void advertise(Client& client, const ClientAdvertise& request);
  void refuse(Client& client, const std::string& reason);
  void queue_text(Client& client, FrameLane lane, std::string text);

  FoxgloveHubConfig config_;
  std::shared_ptr<const std::string> server_info_;
  std::shared_ptr<const std::string> advertise_;
  std::map<FoxgloveClientId, Client> clients_;
  FoxgloveClientId next_id_ = 1;
  std::array<std::size_t, kSessionChannelCount> subscribers_{};  // subscriptions per channel, all clients
  FoxgloveHubCounters counters_;
};

}  // namespace fogbot::console
