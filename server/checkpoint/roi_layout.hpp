#pragma once
// The checkpoint layout of a robot's detection search state (vision::TrackingState): the frame size,
// the full-search and band counters, the ROI tracker's last update and its tracks (at most
// vision::kMaxRoiTracks). docs/fleet.md, "The pickup checkpoint", gives the whole layout.
#include "server/checkpoint/checkpoint_io.hpp"
#include "server/vision/frame_pipeline.hpp"

namespace fogbot::server::checkpoint {

/// Writes the search state: 18 bytes, 8 more with a last update, and 81 a track.
void layout(CheckpointWriter& out, const vision::TrackingState& roi);
/// Reads and checks it (finite floats, counts, times within the bound).
void layout(CheckpointReader& in, vision::TrackingState& roi);

}  // namespace fogbot::server::checkpoint
