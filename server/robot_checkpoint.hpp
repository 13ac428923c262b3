#pragma once
// A robot's pickup checkpoint: the dynamic part of its cloud-side state (server/robot_state.hpp) that
// another relay node needs to resume a pickup where it was, as bytes for the fleet's key-value bucket
// (docs/fleet.md, "The pickup checkpoint"). In it: the pickup session's state with its controller's,
// and the detection's ROI tracks. Not in it: the configuration (the new node has its own, validated) and the
// route (the new node has its own sessions). Pure: no sockets, no clock.
//
// The layout is versioned, explicit and little-endian (server/checkpoint/*_layout.hpp, one function
// per part written once for both directions). Decoding untrusted bytes never reads out of bounds,
// never sizes anything from an unchecked length, and refuses a bad version, truncation, trailing bytes
// and values out of range, naming the field.
//
// Times: every absolute time in a checkpoint is on the writing node's monotonic clock. The reader
// moves them into its own clock with shift_times (delta_us: reader's clock minus writer's, from the
// node-to-node clock sync); every time field of every part has its shift_times next to its type.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "server/checkpoint/checkpoint_io.hpp"
#include "server/pickup_session.hpp"
#include "server/robot_state.hpp"
#include "server/vision/frame_pipeline.hpp"

namespace fogbot::server {

/// The layout version this build writes and the only one it reads (the checkpoint's first byte).
inline constexpr std::uint8_t kCheckpointVersion = 3;
/// No checkpoint is larger: version 1 + robot id 4 + session 91 + controller 6,348 (odometry history
/// of 128 samples in doubles, 16 pending frames, the tag's place, a search driving back in front of
/// the tag) + ROI 5,210 (64 tracks) = 11,654 bytes. A pickup's checkpoint is typically under 4 KiB (telemetry's odometry is written as floats, frames are drained
/// by the step, one or two tracks).
inline constexpr std::size_t kMaxCheckpointBytes = 12 * 1024;
/// The largest time shift shift_times accepts (about 36,000 years).
inline constexpr std::int64_t kMaxCheckpointShiftUs = checkpoint::kMaxTimeUs;

/// What a checkpoint holds.
struct RobotCheckpoint {
  std::uint32_t robot_id = 0;
  PickupCheckpoint pickup;
  vision::TrackingState roi;
};

/// The checkpoint of a robot's cloud-side state (its route left out).
RobotCheckpoint checkpoint_of(const RobotCloudState& state);

/// The checkpoint's bytes. Throws std::invalid_argument for a state beyond a capacity (a count no
/// owner produces: more than MotionHistory::capacity samples, pending_capacity frames or
/// vision::kMaxRoiTracks tracks).
std::vector<std::uint8_t> encode_checkpoint(const RobotCheckpoint& checkpoint);
/// encode_checkpoint(checkpoint_of(state)).
std::vector<std::uint8_t> encode_checkpoint(const RobotCloudState& state);

/// A decoded checkpoint, or why the bytes were refused.
struct CheckpointDecode {
  std::optional<RobotCheckpoint> checkpoint;  // set exactly when error is none
  CheckpointError error = CheckpointError::none;
  const char* field = "";  // the field refused ("version", "end" for trailing bytes)
};
/// Decodes and checks untrusted bytes; times are still on the writer's clock (see shift_times).
CheckpointDecode decode_checkpoint(std::span<const std::uint8_t> bytes);

/// Moves every absolute time of the checkpoint by delta_us: the pickup's (server::shift_times of
/// PickupCheckpoint) and the ROI tracks' (vision::shift_times of TrackingState). False, and nothing
/// moved, when |delta_us| > kMaxCheckpointShiftUs.
bool shift_times(RobotCheckpoint& checkpoint, std::int64_t delta_us);

}  // namespace fogbot::server
