#pragma once
// The checkpoint layout of a pickup session's state (server::PickupCheckpoint): its flags, start time,
// sequence numbers, the final status being repeated, then the controller's state
// (controller_layout.hpp). docs/fleet.md, "The pickup checkpoint", gives the whole layout.
#include "server/checkpoint/checkpoint_io.hpp"
#include "server/pickup_session.hpp"

namespace fogbot::server::checkpoint {

/// Writes the session's state.
void layout(CheckpointWriter& out, const PickupCheckpoint& session);
/// Reads and checks it; the final status's reason text is set from its code.
void layout(CheckpointReader& in, PickupCheckpoint& session);

}  // namespace fogbot::server::checkpoint
