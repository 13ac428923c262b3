#pragma once
// What NatsLink counted (its connection, messages by subject kind, queues, the watch), as plain data
// for the report.
#include <array>
#include <cstdint>
#include <string>

#include "server/cluster/cluster_config.hpp"

namespace fogbot::server::cluster {

/// What the link counted: read at any time from the network thread.
struct NatsLinkStats {
  bool connected = false;
  std::string connected_url;
  std::uint64_t disconnects = 0, reconnects = 0;
  std::array<std::uint64_t, kSubjectKinds> published{}, publish_dropped{}, received{}, receive_dropped{};
  std::uint64_t publish_errors = 0;
  std::uint64_t kv_queued = 0, kv_replaced = 0, kv_refused = 0;
  std::uint64_t watch_updates = 0, watch_dropped = 0, watch_restarts = 0;
  bool buckets_ready = false;
};

}  // namespace fogbot::server::cluster
