#pragma once
// How long a detection job waited before a worker took it, without a clock shared with its node: the
// job's send time is on the node's clock, the worker's "now" on its own, so their difference is the
// clocks' offset plus the job's transit and wait. The smallest difference seen from a node (a job
// taken at once from an empty queue) stands for the offset plus the least transit; a job's age is
// its difference beyond that. The smallest is kept over two windows of window_us, so that a slow
// drift between the clocks (or a restarted node) is followed. Pure: time is an argument.
#include <cstdint>
#include <map>
#include <optional>

namespace fogbot::server::detect {

class JobAges {
 public:
  explicit JobAges(std::int64_t window_us = 30'000'000) : window_us_(window_us) {}

  /// The age of a job of `node_id` sent at sent_us (the node's clock) and taken at now_us (this
  /// machine's): 0 for the quickest job of the last one or two windows.
  std::int64_t age_us(std::uint32_t node_id, std::int64_t sent_us, std::int64_t now_us) {
    Node& node = nodes_[node_id];
    const std::int64_t difference_us = now_us - sent_us;  // both within +-2^60 (the codec checks sent_us)
    if (!node.window_start_us || now_us - *node.window_start_us >= window_us_) {
      node.previous_min_us = node.current_min_us;
      node.current_min_us = difference_us;
      node.window_start_us = now_us;
    } else if (difference_us < *node.current_min_us) {
      node.current_min_us = difference_us;
    }
    std::int64_t base_us = *node.current_min_us;
    if (node.previous_min_us && *node.previous_min_us < base_us) base_us = *node.previous_min_us;
    return difference_us - base_us;
  }

 private:
  struct Node {
    std::optional<std::int64_t> window_start_us, current_min_us, previous_min_us;
  };
  std::int64_t window_us_;
  std::map<std::uint32_t, Node> nodes_;
};

}  // namespace fogbot::server::detect
