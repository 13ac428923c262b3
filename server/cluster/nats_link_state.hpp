#pragma once
// NatsLink's shared state, private to nats_link.cpp and nats_kv_worker.cpp: the connection handle,
// the queues and their locks, the counters, and the flags that end the threads. Every thread and
// every closure posted to the io_context holds it by shared_ptr, so it outlives them all.
#include <nats/nats.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "server/cluster/nats_link.hpp"

namespace fogbot::server::cluster {

/// One message for the publisher thread to publish.
struct PublisherOp {
  std::string subject;
  std::vector<std::uint8_t> bytes;
  SubjectKind subject_kind = SubjectKind::robot_down;
};

/// A key-value worker's queue and the threads' shared view of it.
struct KvLane {
  KvLane(Bucket which, std::size_t bound, bool latest_wins) : bucket(which), queue(bound, latest_wins) {}
  Bucket bucket;
  std::mutex mutex;
  std::condition_variable wake;
  KvQueue queue;
  std::thread thread;
};

struct NatsLinkState : std::enable_shared_from_this<NatsLinkState> {
  NatsLinkState(boost::asio::io_context& io_context, const NatsLinkConfig& link_config, NatsLinkHandlers link_handlers)
      : io(io_context),
        config(link_config),
        handlers(std::move(link_handlers)),
        attach(Bucket::attach, link_config.kv_queue, false),
        pickup(Bucket::pickup, link_config.kv_queue, true) {}

  boost::asio::io_context& io;
  const NatsLinkConfig config;
  const NatsLinkHandlers handlers;

  // Set once the publisher thread has a connection handle (cnats retries a failed first connect
  // in the background, so there is one even while no server answers).
  std::mutex connection_mutex;
  std::condition_variable connection_ready;
  natsConnection* connection = nullptr;
  bool connect_done = false;  // the publisher thread tried (connection stays nullptr if cnats refused)

  std::atomic<bool> stopping{false};
  bool alive = true;  // network thread only: false once stop() ran, so posted closures do nothing

  std::mutex publisher_mutex;
  std::condition_variable publisher_wake;
  std::deque<PublisherOp> publisher_ops;
  // The subscriptions the network thread wants (a set, bounded by the subjects there are, not a
  // queue of changes); the publisher thread brings cnats' in line with it.
  std::map<std::string, Subscription> wanted_subscriptions;
  bool subscriptions_changed = false;
  std::thread publisher;

  KvLane attach, pickup;
  std::thread watcher;
  std::mutex watcher_mutex;
  std::condition_variable watcher_wake;  // the watch thread's pauses (stop wakes it)
  std::atomic<bool> watch_restart{false};

  // Messages and watch updates posted to the io_context and not yet handled.
  std::atomic<std::size_t> inbound{0}, watch_inbound{0};

  // Counters (NatsLinkStats).
  std::atomic<bool> connected{false};
  std::atomic<int> buckets_bound{0};
  std::atomic<std::uint64_t> reconnects{0}, disconnects{0}, publish_errors{0};
  std::array<std::atomic<std::uint64_t>, kSubjectKinds> published{}, publish_dropped{}, received{}, receive_dropped{};
  std::atomic<std::uint64_t> kv_queued{0}, kv_replaced{0}, kv_refused{0};
  std::atomic<std::uint64_t> watch_updates{0}, watch_dropped{0}, watch_restarts{0};
  mutable std::mutex url_mutex;
  std::string connected_url;

  /// Waits until the connection handle exists; nullptr when stopping first.
  natsConnection* wait_for_connection();
  /// Posts a key-value result to the network thread.
  void post_result(KvResult result);
};

/// Binds (creating when absent) the lane's bucket, then runs its queue until stopping.
void run_kv_lane(const std::shared_ptr<NatsLinkState>& state, KvLane& lane);
/// Watches the attach bucket until stopping: every value to handlers.on_watch, restarting after a
/// reconnection or a dropped update.
void run_attach_watch(const std::shared_ptr<NatsLinkState>& state);
/// Microseconds of the monotonic clock (the one every fogbot process uses).
std::int64_t link_now_us();

}  // namespace fogbot::server::cluster
