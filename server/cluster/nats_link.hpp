#pragma once
// fogbot-server's connection to the fleet's NATS cluster (docs/fleet.md), over cnats (libnats-dev):
// connects to the servers in the order given and reconnects for ever (short waits, a reconnect
// buffer for what is published meanwhile), publishes envelopes, holds subscriptions, and runs every
// JetStream key-value operation (bucket creation, get, create, compare-and-swap update, put, delete,
// the attach bucket's watch) on threads of its own with bounded queues. Every public call only
// queues and returns: nothing here ever makes the network thread wait for NATS. What arrives (a
// message, a key-value result, a watch update) is posted to the io_context and handed to the
// handlers on the network thread; messages and watch updates waiting there are bounded, and what
// did not fit is counted (a dropped watch update restarts the watch, which replays every value).
//
// Threads: fogbot-nats-pub (connection, publishes, subscriptions), fogbot-kv-attach and
// fogbot-kv-pickup (one per bucket, so that a stalled checkpoint never delays an attachment
// record), fogbot-kv-watch (the attach bucket's watch), and cnats' own.
#include <boost/asio.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "server/cluster/cluster_config.hpp"
#include "server/cluster/kv_queue.hpp"
#include "server/cluster/nats_link_stats.hpp"
#include "server/cluster/remote_routes.hpp"

namespace fogbot::server::cluster {

struct NatsLinkState;  // nats_link_state.hpp: private to the link's sources

/// How a key-value operation ended.
enum class KvStatus : std::uint8_t {
  ok,         // done (get: found)
  not_found,  // get: the key is absent or deleted
  conflict,   // create: the key exists; update: the revision moved on (`current`: the value now)
  failed,     // no answer (time-out, no connection, bucket not ready): nothing is known
};
const char* to_string(KvStatus status);

/// A value of a bucket.
struct KvEntry {
  std::string key;
  std::vector<std::uint8_t> value;
  std::uint64_t revision = 0;
  bool deleted = false;  // a delete or purge marker (watch only)
};

/// The result of one KvRequest, on the network thread.
struct KvResult {
  Bucket bucket = Bucket::attach;
  KvOpKind kind = KvOpKind::get;
  std::string key;
  std::uint64_t tag = 0;
  KvStatus status = KvStatus::failed;
  std::uint64_t revision = 0;     // the new revision of a write that took
  std::optional<KvEntry> current;  // get: the value; conflict: the value as read again (none: absent)
  std::int64_t queued_us = 0;      // the request's queued_us, passed back
  std::int64_t call_us = 0;        // the cnats call itself
  std::string error;               // cnats' text when it did not take (empty when ok)
};

struct NatsLinkConfig {
  std::vector<std::string> servers;
  std::string name;  // the connection's name in the NATS server's monitoring
  int reconnect_wait_ms = 50;
  int reconnect_buffer_bytes = 8 << 20;
  int kv_timeout_ms = 2000;
  int replicas = 1;
  std::string attach_bucket, pickup_bucket;
  std::size_t publish_queue = 4096, inbound_queue = 4096, kv_queue = 256;
};

struct NatsLinkHandlers {
  /// A message on a subscription (bytes valid during the call).
  std::function<void(const Subscription& on, std::span<const std::uint8_t> bytes)> on_message;
  std::function<void(KvResult result)> on_kv;
  /// A value of the attach bucket as its watch saw it (every value again after a watch restart).
  std::function<void(const KvEntry& entry)> on_watch;
};

class NatsLink {
 public:
  /// Starts the threads (the connection is made on fogbot-nats-pub). The handlers run on the thread
  /// that runs `io`. Throws std::invalid_argument for an empty server list.
  NatsLink(boost::asio::io_context& io, const NatsLinkConfig& config, NatsLinkHandlers handlers);
  /// stop().
  ~NatsLink();
  NatsLink(const NatsLink&) = delete;
  NatsLink& operator=(const NatsLink&) = delete;

  /// Ends the threads and closes the connection; no handler runs afterwards. The waits are bounded
  /// by one key-value time-out at most (a call under way is cut short by the closed connection).
  void stop();

  /// Queues a message. False when the queue was full: the oldest waiting message made room (it is
  /// counted as dropped for its kind).
  bool publish(const std::string& subject, std::vector<std::uint8_t> bytes, SubjectKind kind);
  /// Holds or ends a subscription of `subject`; messages arrive as `on`. The link keeps the set of
  /// subscriptions wanted (not a queue of changes) and cnats' follows it.
  void subscribe(const std::string& subject, const Subscription& on);
  void unsubscribe(const std::string& subject);
  /// Queues a key-value operation for its bucket's worker. False (nothing will come back) when the
  /// queue is full.
  bool kv(KvRequest request);

  [[nodiscard]] NatsLinkStats stats() const;

 private:
  std::shared_ptr<NatsLinkState> state_;
};

}  // namespace fogbot::server::cluster
