#include "server/cluster/nats_link.hpp"

#include <pthread.h>

#include <chrono>
#include <optional>
#include <stdexcept>

#include "server/cluster/nats_link_state.hpp"

namespace fogbot::server::cluster {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kStatusPollPeriod = std::chrono::milliseconds(100);

void name_thread(const char* name) { pthread_setname_np(pthread_self(), name); }

/// One subscription's closure for cnats: it holds the link's state alive until cnats says the
/// subscription's handler has returned for the last time (on_complete deletes it). cnats may
/// complete a subscription at any time (closing the connection completes them all), so nothing but
/// the handler reads the closure; the publisher thread keeps the subscription's handle instead.
struct SubscriptionEntry {
  std::shared_ptr<NatsLinkState> state;
  Subscription on;
};

void on_nats_message(natsConnection*, natsSubscription*, natsMsg* msg, void* closure) {
  auto* entry = static_cast<SubscriptionEntry*>(closure);
  NatsLinkState& state = *entry->state;
  const auto kind = static_cast<std::size_t>(entry->on.kind);
  const auto* data = reinterpret_cast<const std::uint8_t*>(natsMsg_GetData(msg));
  std::vector<std::uint8_t> bytes(data, data + natsMsg_GetDataLength(msg));
  natsMsg_Destroy(msg);
  if (state.inbound.fetch_add(1) >= state.config.inbound_queue) {
    state.inbound.fetch_sub(1);
    ++state.receive_dropped[kind];
    return;
  }
  ++state.received[kind];
  boost::asio::post(state.io, [shared = entry->state, on = entry->on, bytes = std::move(bytes)] {
    shared->inbound.fetch_sub(1);
    if (shared->alive) shared->handlers.on_message(on, bytes);
  });
}

void on_subscription_complete(void* closure) { delete static_cast<SubscriptionEntry*>(closure); }

/// cnats needs a callback to connect in the background when no server answers at first; the link
/// polls the connection's status instead of taking cnats' callbacks (they run on cnats' threads at
/// times the link cannot bound).
void on_connected_later(natsConnection*, void*) {}

natsConnection* connect(const NatsLinkConfig& config) {
  natsOptions* options = nullptr;
  if (natsOptions_Create(&options) != NATS_OK) return nullptr;
  std::vector<const char*> urls;
  for (const std::string& url : config.servers) urls.push_back(url.c_str());
  natsOptions_SetServers(options, urls.data(), static_cast<int>(urls.size()));
  natsOptions_SetNoRandomize(options, true);  // the order given: a deployment spreads its nodes by it
  natsOptions_SetName(options, config.name.c_str());
  natsOptions_SetMaxReconnect(options, -1);
  natsOptions_SetReconnectWait(options, config.reconnect_wait_ms);
  natsOptions_SetReconnectJitter(options, 10, 10);
  natsOptions_SetReconnectBufSize(options, config.reconnect_buffer_bytes);
  natsOptions_SetTimeout(options, 1000);
  // A server that stops answering without closing the socket (a lost machine) is found within
  // about two seconds, not the two minutes of cnats' default.
  natsOptions_SetPingInterval(options, 1000);
  natsOptions_SetMaxPingsOut(options, 2);
  natsOptions_SetNoEcho(options, true);       // a node never hears its own messages
  natsOptions_SetSendAsap(options, true);     // written at once by the publisher thread, not batched
  natsOptions_SetRetryOnFailedConnect(options, true, on_connected_later, nullptr);
  natsConnection* nc = nullptr;
  const natsStatus status = natsConnection_Connect(&nc, options);
  natsOptions_Destroy(options);
  return status == NATS_OK || status == NATS_NOT_YET_CONNECTED ? nc : nullptr;
}

void poll_status(NatsLinkState& state, natsConnection* nc, natsStatistics* statistics) {
  const bool now_connected = natsConnection_Status(nc) == NATS_CONN_STATUS_CONNECTED;
  if (state.connected.exchange(now_connected) && !now_connected) ++state.disconnects;
  std::uint64_t reconnects = 0;
  if (natsConnection_GetStats(nc, statistics) == NATS_OK &&
      natsStatistics_GetCounts(statistics, nullptr, nullptr, nullptr, nullptr, &reconnects) == NATS_OK &&
      reconnects != state.reconnects.exchange(reconnects)) {
    state.watch_restart = true;  // the watch's consumer may have lived on the lost server
  }
  char url[256] = {0};
  if (!now_connected || natsConnection_GetConnectedUrl(nc, url, sizeof url) != NATS_OK) url[0] = '\0';
  const std::lock_guard lock(state.url_mutex);
  state.connected_url = url;
}

void end_subscription(natsSubscription* handle) {
  natsSubscription_Unsubscribe(handle);  // on_subscription_complete frees the closure afterwards
  natsSubscription_Destroy(handle);      // the handle stays valid until this, closed or not
}

/// Brings the held subscriptions in line with the wanted ones.
void reconcile(const std::shared_ptr<NatsLinkState>& shared, natsConnection* nc,
               const std::map<std::string, Subscription>& wanted, std::map<std::string, natsSubscription*>& held) {
  for (auto it = held.begin(); it != held.end();) {
    if (wanted.contains(it->first)) {
      ++it;
    } else {
      end_subscription(it->second);
      it = held.erase(it);
    }
  }
  for (const auto& [subject, on] : wanted) {
    if (held.contains(subject)) continue;
    auto* entry = new SubscriptionEntry{shared, on};
    natsSubscription* handle = nullptr;
    if (natsConnection_Subscribe(&handle, nc, subject.c_str(), on_nats_message, entry) != NATS_OK) {
      delete entry;  // tried again at the next change
      ++shared->publish_errors;
      continue;
    }
    // A slow network thread drops messages at the link's own bound, not cnats' (65536).
    natsSubscription_SetPendingLimits(handle, static_cast<int>(shared->config.inbound_queue), 64 << 20);
    // Refused only when the subscription already ended (the connection closed under it): the
    // closure then stays allocated, once, at shutdown, since its handler may still be running.
    natsSubscription_SetOnCompleteCB(handle, on_subscription_complete, entry);
    held.emplace(subject, handle);
  }
}

void run_publisher(const std::shared_ptr<NatsLinkState>& shared) {
  name_thread("fogbot-nats-pub");
  NatsLinkState& state = *shared;
  natsConnection* nc = connect(state.config);
  {
    const std::lock_guard lock(state.connection_mutex);
    state.connection = nc;
    state.connect_done = true;
  }
  state.connection_ready.notify_all();
  if (nc == nullptr) return;
  natsStatistics* statistics = nullptr;
  natsStatistics_Create(&statistics);
  std::map<std::string, natsSubscription*> subscriptions;
  auto next_poll = Clock::now();
  while (!state.stopping) {
    std::deque<PublisherOp> ops;
    std::optional<std::map<std::string, Subscription>> wanted;
    {
      std::unique_lock lock(state.publisher_mutex);
      state.publisher_wake.wait_until(lock, next_poll, [&] {
        return state.stopping || !state.publisher_ops.empty() || state.subscriptions_changed;
      });
      ops.swap(state.publisher_ops);
      if (state.subscriptions_changed) wanted = state.wanted_subscriptions;
      state.subscriptions_changed = false;
    }
    if (wanted) reconcile(shared, nc, *wanted, subscriptions);
    for (PublisherOp& op : ops) {
      const auto kind = static_cast<std::size_t>(op.subject_kind);
      if (natsConnection_Publish(nc, op.subject.c_str(), op.bytes.data(), static_cast<int>(op.bytes.size())) == NATS_OK) {
        ++state.published[kind];
      } else {
        ++state.publish_errors;  // the reconnect buffer is full, or the connection closed
        ++state.publish_dropped[kind];
      }
    }
    if (Clock::now() >= next_poll) {
      poll_status(state, nc, statistics);
      next_poll = Clock::now() + kStatusPollPeriod;
    }
  }
  for (auto& [subject, handle] : subscriptions) end_subscription(handle);
  natsStatistics_Destroy(statistics);
}

}  // namespace

const char* to_string(KvStatus status) {
  switch (status) {
    case KvStatus::ok: return "ok";
    case KvStatus::not_found: return "not_found";
    case KvStatus::conflict: return "conflict";
    case KvStatus::failed: return "failed";
  }
  return "?";
}

std::int64_t link_now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(Clock::now().time_since_epoch()).count();
}

natsConnection* NatsLinkState::wait_for_connection() {
  std::unique_lock lock(connection_mutex);
  connection_ready.wait(lock, [&] { return stopping || connect_done; });
  return stopping ? nullptr : connection;
}

void NatsLinkState::post_result(KvResult result) {
  boost::asio::post(io, [shared = shared_from_this(), result = std::move(result)]() mutable {
    if (shared->alive) shared->handlers.on_kv(std::move(result));
  });
}

NatsLink::NatsLink(boost::asio::io_context& io, const NatsLinkConfig& config, NatsLinkHandlers handlers)
    : state_(std::make_shared<NatsLinkState>(io, config, std::move(handlers))) {
  if (config.servers.empty()) throw std::invalid_argument("NatsLink needs at least one server");
  state_->publisher = std::thread(run_publisher, state_);
  state_->attach.thread = std::thread(run_kv_lane, state_, std::ref(state_->attach));
  state_->pickup.thread = std::thread(run_kv_lane, state_, std::ref(state_->pickup));
  state_->watcher = std::thread(run_attach_watch, state_);
}

NatsLink::~NatsLink() { stop(); }

void NatsLink::stop() {
  NatsLinkState& s = *state_;
  if (s.stopping.exchange(true)) return;
  s.alive = false;
  s.publisher_wake.notify_all();
  s.connection_ready.notify_all();
  for (KvLane* lane : {&s.attach, &s.pickup}) lane->wake.notify_all();
  s.watcher_wake.notify_all();
  natsConnection* nc = nullptr;
  {
    const std::lock_guard lock(s.connection_mutex);
    nc = s.connection;
  }
  // Closing releases the key-value calls and the watch still waiting for an answer: no join waits
  // a time-out. (Stopping the watcher here instead would ask JetStream to delete its consumer, and
  // wait for the answer on this thread.)
  if (nc != nullptr) natsConnection_Close(nc);
  for (std::thread* t : {&s.publisher, &s.attach.thread, &s.pickup.thread, &s.watcher}) {
    if (t->joinable()) t->join();
  }
  if (nc != nullptr) natsConnection_Destroy(nc);
}

bool NatsLink::publish(const std::string& subject, std::vector<std::uint8_t> bytes, SubjectKind kind) {
  NatsLinkState& s = *state_;
  if (s.stopping) return false;
  bool room = true;
  {
    const std::lock_guard lock(s.publisher_mutex);
    if (s.publisher_ops.size() >= s.config.publish_queue) {
      // The oldest message makes room: of two commands, the newer is the one worth sending.
      room = false;
      ++s.publish_dropped[static_cast<std::size_t>(s.publisher_ops.front().subject_kind)];
      s.publisher_ops.pop_front();
    }
    s.publisher_ops.push_back(PublisherOp{subject, std::move(bytes), kind});
  }
  s.publisher_wake.notify_one();
  return room;
}

void NatsLink::subscribe(const std::string& subject, const Subscription& on) {
  NatsLinkState& s = *state_;
  {
    const std::lock_guard lock(s.publisher_mutex);
    s.wanted_subscriptions.insert_or_assign(subject, on);
    s.subscriptions_changed = true;
  }
  s.publisher_wake.notify_one();
}

void NatsLink::unsubscribe(const std::string& subject) {
  NatsLinkState& s = *state_;
  {
    const std::lock_guard lock(s.publisher_mutex);
    s.subscriptions_changed = s.wanted_subscriptions.erase(subject) > 0 || s.subscriptions_changed;
  }
  s.publisher_wake.notify_one();
}

bool NatsLink::kv(KvRequest request) {
  NatsLinkState& s = *state_;
  if (s.stopping) return false;
  KvLane& lane = request.bucket == Bucket::attach ? s.attach : s.pickup;
  KvPush pushed = KvPush::full;
  {
    const std::lock_guard lock(lane.mutex);
    pushed = lane.queue.push(std::move(request));
  }
  if (pushed == KvPush::full) {
    ++s.kv_refused;
    return false;
  }
  ++(pushed == KvPush::replaced ? s.kv_replaced : s.kv_queued);
  lane.wake.notify_one();
  return true;
}

NatsLinkStats NatsLink::stats() const {
  const NatsLinkState& s = *state_;
  NatsLinkStats out;
  out.connected = s.connected;
  {
    const std::lock_guard lock(s.url_mutex);
    out.connected_url = s.connected_url;
  }
  out.disconnects = s.disconnects;
  out.reconnects = s.reconnects;
  for (std::size_t i = 0; i < kSubjectKinds; ++i) {
    out.published[i] = s.published[i];
    out.publish_dropped[i] = s.publish_dropped[i];
    out.received[i] = s.received[i];
    out.receive_dropped[i] = s.receive_dropped[i];
  }
  out.publish_errors = s.publish_errors;
  out.kv_queued = s.kv_queued;
  out.kv_replaced = s.kv_replaced;
  out.kv_refused = s.kv_refused;
  out.watch_updates = s.watch_updates;
  out.watch_dropped = s.watch_dropped;
  out.watch_restarts = s.watch_restarts;
  out.buckets_ready = s.buckets_bound == 2;
  return out;
}

}  // namespace fogbot::server::cluster
