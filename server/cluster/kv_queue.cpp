#include "server/cluster/kv_queue.hpp"

#include <algorithm>
#include <stdexcept>

namespace fogbot::server::cluster {

const char* to_string(Bucket bucket) {
  switch (bucket) {
    case Bucket::attach: return "attach";
    case Bucket::pickup: return "pickup";
  }
  return "?";
}

const char* to_string(KvOpKind kind) {
  switch (kind) {
    case KvOpKind::get: return "get";
    case KvOpKind::create: return "create";
    case KvOpKind::update: return "update";
    case KvOpKind::put: return "put";
    case KvOpKind::erase: return "erase";
  }
  return "?";
}

KvQueue::KvQueue(std::size_t bound, bool latest_wins) : bound_(bound), latest_wins_(latest_wins) {
  if (bound == 0) throw std::invalid_argument("kv queue bound must be > 0");
}

KvPush KvQueue::push(KvRequest request) {
  if (request.kind == KvOpKind::get) {
    if (size() >= bound_) return KvPush::full;
    reads_.push_back(std::move(request));
    return KvPush::queued;
  }
  if (latest_wins_) {
    // At most a few hundred robots wait here: a scan costs less than keeping an index in step.
    const auto same = std::find_if(writes_.begin(), writes_.end(), [&](const KvRequest& r) { return r.key == request.key; });
    if (same != writes_.end()) {
      *same = std::move(request);
      return KvPush::replaced;
    }
  }
  if (size() >= bound_) return KvPush::full;
  writes_.push_back(std::move(request));
  return KvPush::queued;
}

std::optional<KvRequest> KvQueue::pop() {
  std::deque<KvRequest>& from = !reads_.empty() ? reads_ : writes_;
  if (from.empty()) return std::nullopt;
  KvRequest next = std::move(from.front());
  from.pop_front();
  return next;
}

}  // namespace fogbot::server::cluster
