#pragma once
// The queue of JetStream key-value operations between the network thread and a key-value worker
// thread (NatsLink), bounded. Reads go first, in order. Writes go in order, or, for a bucket whose
// values replace each other (pickup checkpoints), latest-wins per key: a write for a key that still
// waits replaces the waiting one in its place, so a stalled cluster holds at most one checkpoint
// per robot. Pure (the worker holds the lock): no threads, no NATS.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace fogbot::server::cluster {

/// Which bucket an operation is for.
enum class Bucket : std::uint8_t { attach = 0, pickup = 1 };
const char* to_string(Bucket bucket);

enum class KvOpKind : std::uint8_t {
  get,     // the key's value
  create,  // the value, only if the key is absent
  update,  // the value, only if the key's revision is still `revision`
  put,     // the value, whatever is there
  erase,   // a delete marker
};
const char* to_string(KvOpKind kind);

/// One key-value operation, as the network thread asks for it.
struct KvRequest {
  Bucket bucket = Bucket::attach;
  KvOpKind kind = KvOpKind::get;
  std::string key;
  std::vector<std::uint8_t> value;  // create, update, put
  std::uint64_t revision = 0;       // update
  std::uint64_t tag = 0;            // the caller's, returned with the result
  std::int64_t queued_us = 0;       // when it was queued (the caller's clock)
};

/// Why push refused or replaced a request.
enum class KvPush : std::uint8_t { queued, replaced, full };

class KvQueue {
 public:
  /// bound: requests waiting at most (>= 1). latest_wins: writes of one key replace each other.
  KvQueue(std::size_t bound, bool latest_wins);

  KvPush push(KvRequest request);
  /// The next request: a read if one waits, else the oldest write (nothing when empty).
  std::optional<KvRequest> pop();
  [[nodiscard]] std::size_t size() const { return reads_.size() + writes_.size(); }
  [[nodiscard]] bool empty() const { return size() == 0; }

 private:
  std::size_t bound_;
  bool latest_wins_;
  std::deque<KvRequest> reads_;
  std::deque<KvRequest> writes_;
};

}  // namespace fogbot::server::cluster
