#pragma once
// The checkpoint layout of the pickup controller's state (ibvs::PickupController::State): its phase,
// the status the operators see (its texts as reason codes), the counters, the units' states
// (unit_layout.hpp), the pending frames, the tag lock and the liveness times. docs/fleet.md,
// "The pickup checkpoint", gives the whole layout.
#include "server/checkpoint/checkpoint_io.hpp"
#include "server/ibvs/pickup_controller.hpp"

namespace fogbot::server::checkpoint {

/// Writes the controller's state.
void layout(CheckpointWriter& out, const ibvs::PickupController::State& controller);
/// Reads and checks it; the status's reason texts are set from the decoded codes.
void layout(CheckpointReader& in, ibvs::PickupController::State& controller);

}  // namespace fogbot::server::checkpoint
