// libFuzzer target: the pickup checkpoint's decoder must never crash, read out of bounds, overflow or
// allocate without bound on any input, and whatever it accepts must encode, decode again and shift by
// the largest shift. Run by tests/protocol/fuzz_run.sh (the server_checkpoint_fuzz test) on the seeds
// in server/fuzz/corpus/ (written by tests/server/robot_checkpoint_bad_input_test.cpp).
#include <cstddef>
#include <cstdint>
#include <span>

#include "server/robot_checkpoint.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace fogbot::server;
  const CheckpointDecode decoded = decode_checkpoint(std::span<const std::uint8_t>(data, size));
  if (!decoded.checkpoint) return 0;
  const CheckpointDecode again = decode_checkpoint(encode_checkpoint(*decoded.checkpoint));
  if (!again.checkpoint) __builtin_trap();
  for (const std::int64_t delta : {kMaxCheckpointShiftUs, -kMaxCheckpointShiftUs}) {
    RobotCheckpoint shifted = *decoded.checkpoint;
    if (!shift_times(shifted, delta)) __builtin_trap();
  }
  return 0;
}
