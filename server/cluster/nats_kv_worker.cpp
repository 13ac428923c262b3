// NatsLink's key-value threads: one worker per bucket running its queue, and the attach bucket's
// watch. Each makes its own JetStream context on the link's connection.
#include <pthread.h>

#include <chrono>
#include <cstring>

#include "server/cluster/nats_link_state.hpp"

namespace fogbot::server::cluster {
namespace {

constexpr auto kBindRetry = std::chrono::milliseconds(250);
constexpr int kWatchPollMs = 200;
/// Watch updates waiting for the network thread at most; beyond it the watch restarts.
constexpr std::size_t kWatchInboundLimit = 65536;

/// Sleeps for `wait` unless the link stops first; false when it stops.
bool pause(NatsLinkState& state, std::mutex& mutex, std::condition_variable& wake, std::chrono::milliseconds wait) {
  std::unique_lock lock(mutex);
  wake.wait_for(lock, wait, [&] { return state.stopping.load(); });
  return !state.stopping;
}

KvEntry to_entry(kvEntry* e) {
  KvEntry entry;
  entry.key = kvEntry_Key(e);
  const auto* data = static_cast<const std::uint8_t*>(kvEntry_Value(e));
  const int length = kvEntry_ValueLen(e);
  if (data != nullptr && length > 0) entry.value.assign(data, data + length);
  entry.revision = kvEntry_Revision(e);
  entry.deleted = kvEntry_Operation(e) != kvOp_Put;
  return entry;
}

/// A JetStream context whose API calls wait at most the link's key-value time-out.
jsCtx* jetstream(natsConnection* nc, int timeout_ms) {
  jsOptions options;
  jsOptions_Init(&options);
  options.Wait = timeout_ms;
  jsCtx* js = nullptr;
  return natsConnection_JetStream(&js, nc, &options) == NATS_OK ? js : nullptr;
}

/// The bucket, created when absent (with the link's replicas, one value per key kept), else bound
/// as it is: the first node of the fleet to start creates it.
kvStore* bind_bucket(jsCtx* js, const std::string& name, int replicas, bool create) {
  kvStore* kv = nullptr;
  if (create) {
    kvConfig config;
    kvConfig_Init(&config);
    config.Bucket = name.c_str();
    config.History = 1;
    config.Replicas = replicas;
    if (js_CreateKeyValue(&kv, js, &config) == NATS_OK) return kv;
  }
  return js_KeyValue(&kv, js, name.c_str()) == NATS_OK ? kv : nullptr;
}

/// The value of a key now, after a write that did not take: absent (conflict with nothing),
/// present (conflict with it), or unknown (the read failed too).
void read_back(kvStore* kv, KvResult& result) {
  kvEntry* e = nullptr;
  const natsStatus status = kvStore_Get(&e, kv, result.key.c_str());
  if (status == NATS_OK) {
    result.status = KvStatus::conflict;
    result.current = to_entry(e);
    kvEntry_Destroy(e);
  } else if (status == NATS_NOT_FOUND) {
    result.status = KvStatus::conflict;
  } else {
    result.status = KvStatus::failed;
  }
}

KvResult run_request(kvStore* kv, const KvRequest& request) {
  KvResult result{request.bucket, request.kind, request.key, request.tag, KvStatus::failed, 0, std::nullopt,
                  request.queued_us, 0, {}};
  const auto* data = request.value.data();
  const auto length = static_cast<int>(request.value.size());
  const std::int64_t start = link_now_us();
  natsStatus status = NATS_ERR;
  std::uint64_t revision = 0;
  kvEntry* e = nullptr;
  switch (request.kind) {
    case KvOpKind::get: status = kvStore_Get(&e, kv, request.key.c_str()); break;
    case KvOpKind::create: status = kvStore_Create(&revision, kv, request.key.c_str(), data, length); break;
    case KvOpKind::update: status = kvStore_Update(&revision, kv, request.key.c_str(), data, length, request.revision); break;
    case KvOpKind::put: status = kvStore_Put(&revision, kv, request.key.c_str(), data, length); break;
    case KvOpKind::erase: status = kvStore_Delete(kv, request.key.c_str()); break;
  }
  result.call_us = link_now_us() - start;
  result.revision = revision;
  if (status != NATS_OK) {
    natsStatus last = NATS_OK;
    const char* text = nats_GetLastError(&last);
    result.error = std::string(natsStatus_GetText(status)) + (text != nullptr && *text != '\0' ? std::string(": ") + text : "");
  }
  if (status == NATS_OK) {
    result.status = KvStatus::ok;
    if (e != nullptr) {
      result.current = to_entry(e);
      kvEntry_Destroy(e);
    }
  } else if (request.kind == KvOpKind::get) {
    result.status = status == NATS_NOT_FOUND ? KvStatus::not_found : KvStatus::failed;
  } else if ((request.kind == KvOpKind::create || request.kind == KvOpKind::update) && status == NATS_ERR) {
    // JetStream refused the expected revision ("wrong last sequence"): see what is there now. A
    // time-out or a lost connection stays a failure: the write may or may not have taken.
    read_back(kv, result);
  }
  return result;
}

}  // namespace

void run_kv_lane(const std::shared_ptr<NatsLinkState>& shared, KvLane& lane) {
  pthread_setname_np(pthread_self(), lane.bucket == Bucket::attach ? "fogbot-kv-attach" : "fogbot-kv-pickup");
  NatsLinkState& state = *shared;
  natsConnection* nc = state.wait_for_connection();
  if (nc == nullptr) return;
  jsCtx* js = nullptr;
  kvStore* kv = nullptr;
  const std::string& name = lane.bucket == Bucket::attach ? state.config.attach_bucket : state.config.pickup_bucket;
  // Until the bucket is bound (JetStream may still be electing its leaders), requests wait in the
  // queue; the bounded queue refuses what does not fit.
  while (!state.stopping && kv == nullptr) {
    if (js == nullptr) js = jetstream(nc, state.config.kv_timeout_ms);
    if (js != nullptr) kv = bind_bucket(js, name, state.config.replicas, true);
    if (kv == nullptr && !pause(state, lane.mutex, lane.wake, kBindRetry)) break;
  }
  if (kv != nullptr) ++state.buckets_bound;
  while (kv != nullptr && !state.stopping) {
    std::optional<KvRequest> request;
    {
      std::unique_lock lock(lane.mutex);
      lane.wake.wait(lock, [&] { return state.stopping || !lane.queue.empty(); });
      if (state.stopping) break;
      request = lane.queue.pop();
    }
    if (request) state.post_result(run_request(kv, *request));
  }
  if (kv != nullptr) kvStore_Destroy(kv);
  if (js != nullptr) jsCtx_Destroy(js);
}

void run_attach_watch(const std::shared_ptr<NatsLinkState>& shared) {
  pthread_setname_np(pthread_self(), "fogbot-kv-watch");
  NatsLinkState& state = *shared;
  natsConnection* nc = state.wait_for_connection();
  if (nc == nullptr) return;
  jsCtx* js = nullptr;
  kvStore* kv = nullptr;
  while (!state.stopping) {
    if (js == nullptr) js = jetstream(nc, state.config.kv_timeout_ms);
    if (js != nullptr && kv == nullptr) kv = bind_bucket(js, state.config.attach_bucket, state.config.replicas, false);
    kvWatcher* watch = nullptr;
    if (kv == nullptr || kvStore_WatchAll(&watch, kv, nullptr) != NATS_OK) {
      if (!pause(state, state.watcher_mutex, state.watcher_wake, kBindRetry)) break;
      continue;
    }
    state.watch_restart = false;
    while (!state.stopping && !state.watch_restart) {
      kvEntry* e = nullptr;
      const natsStatus status = kvWatcher_Next(&e, watch, kWatchPollMs);
      if (status == NATS_TIMEOUT || (status == NATS_OK && e == nullptr)) continue;  // idle, or the initial values are in
      if (status != NATS_OK) break;  // stopped, or the watch broke: start it again
      KvEntry entry = to_entry(e);
      kvEntry_Destroy(e);
      ++state.watch_updates;
      if (state.watch_inbound.fetch_add(1) >= kWatchInboundLimit) {
        state.watch_inbound.fetch_sub(1);
        ++state.watch_dropped;
        state.watch_restart = true;  // a restart replays every value: nothing stays missed
        continue;
      }
      boost::asio::post(state.io, [shared, entry = std::move(entry)] {
        shared->watch_inbound.fetch_sub(1);
        if (shared->alive) shared->handlers.on_watch(entry);
      });
    }
    kvWatcher_Destroy(watch);
    if (!state.stopping) ++state.watch_restarts;
  }
  if (kv != nullptr) kvStore_Destroy(kv);
  if (js != nullptr) jsCtx_Destroy(js);
}

}  // namespace fogbot::server::cluster
