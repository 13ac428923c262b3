#include "server/robot_checkpoint.hpp"

#include <array>
#include <cstddef>
#include <stdexcept>

#include "server/checkpoint/roi_layout.hpp"
#include "server/checkpoint/session_layout.hpp"

namespace fogbot::server {

const char* to_string(CheckpointError error) {
  switch (error) {
    case CheckpointError::none: return "none";
    case CheckpointError::bad_version: return "bad version";
    case CheckpointError::truncated: return "truncated";
    case CheckpointError::bad_value: return "bad value";
    case CheckpointError::too_many: return "count beyond capacity";
    case CheckpointError::trailing_bytes: return "trailing bytes";
  }
  return "unknown";
}

RobotCheckpoint checkpoint_of(const RobotCloudState& state) {
  return RobotCheckpoint{state.robot_id, state.pickup.checkpoint(), state.roi};
}

std::vector<std::uint8_t> encode_checkpoint(const RobotCheckpoint& c) {
  // Written into a buffer of the largest size, then copied out at its own size: one allocation.
  std::array<std::uint8_t, kMaxCheckpointBytes> buffer;
  buffer[0] = kCheckpointVersion;
  checkpoint::CheckpointWriter out(std::span<std::uint8_t>(buffer).subspan(1));
  out.unsigned32("robot_id", c.robot_id);
  checkpoint::layout(out, c.pickup);
  checkpoint::layout(out, c.roi);
  if (!out.ok()) throw std::invalid_argument("encode_checkpoint: a count beyond its capacity");
  return std::vector<std::uint8_t>(buffer.begin(), buffer.begin() + static_cast<std::ptrdiff_t>(1 + out.size()));
}

std::vector<std::uint8_t> encode_checkpoint(const RobotCloudState& state) {
  return encode_checkpoint(checkpoint_of(state));
}

CheckpointDecode decode_checkpoint(std::span<const std::uint8_t> bytes) {
  CheckpointDecode result;
  if (bytes.empty() || bytes[0] != kCheckpointVersion) {
    result.error = bytes.empty() ? CheckpointError::truncated : CheckpointError::bad_version;
    result.field = "version";
    return result;
  }
  checkpoint::CheckpointReader in(bytes.subspan(1));
  RobotCheckpoint c;
  in.unsigned32("robot_id", c.robot_id);
  checkpoint::layout(in, c.pickup);
  checkpoint::layout(in, c.roi);
  if (in.ok() && in.remaining() != 0) in.refuse(CheckpointError::trailing_bytes, "end");
  if (!in.ok()) {
    result.error = in.error();
    result.field = in.field();
    return result;
  }
  result.checkpoint = std::move(c);
  return result;
}

bool shift_times(RobotCheckpoint& c, std::int64_t delta_us) {
  if (delta_us < -kMaxCheckpointShiftUs || delta_us > kMaxCheckpointShiftUs) return false;
  shift_times(c.pickup, delta_us);
  vision::shift_times(c.roi, delta_us);
  return true;
}

}  // namespace fogbot::server
