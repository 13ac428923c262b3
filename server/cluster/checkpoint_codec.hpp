#pragma once
// The seam between the fleet and the codec of a robot's pickup state (docs/fleet.md, "Buckets"):
// what a relay node writes to `<prefix>_pickup` while a pickup runs, and how the node a robot
// attaches to continues from it. The fleet stores, signs, ages and routes the bytes; the codec alone
// knows what is in them.
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "server/robot_state.hpp"

namespace fogbot::server::cluster {

class CheckpointCodec {
 public:
  virtual ~CheckpointCodec() = default;
  /// The checkpoint of a robot's state (its pickup and search state; the route is not needed: the
  /// robot and its operators are where they are).
  [[nodiscard]] virtual std::vector<std::uint8_t> encode(const RobotCloudState& state) const = 0;
  /// The state a checkpoint holds, its times moved by delta_us into this node's clock (a time t of
  /// the writer's clock is t + delta_us here); nothing when the bytes are not a checkpoint.
  [[nodiscard]] virtual std::optional<RobotCloudState> restore(std::span<const std::uint8_t> bytes,
                                                               std::int64_t delta_us) const = 0;
};

}  // namespace fogbot::server::cluster
