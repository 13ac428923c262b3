#pragma once
// A recorded camera stream for the emulated robots (docs/fleet.md, "Recorded frames"): the JPEG
// frames as an edge sends them, with the robot's CameraInfo, recorded once (fogbot-record-frames
// renders them with the simulated camera) and played back by any number of emulated robots. The
// file format is ours, versioned and checked on load:
//
//   magic "FBCAMREC" (8 bytes), version u16 (1), width_px u16, height_px u16,
//   frame_period_us u32 (the rate it was recorded at), camera_info_bytes u16, the CameraInfo as its
//   wire payload (docs/protocol.md, type 20: its floats rounded to binary32, as the node gets them), frame_count u32 (1..kMaxRecordedFrames), then per frame
//   capture_offset_us u32 (from the first frame, not decreasing) and jpeg_bytes u32
//   (1..kMaxRecordedFrameBytes) and the JPEG (SOI first, EOI last), and last a checksum u64: FNV-1a
//   64 of every byte before it. Little-endian throughout, nothing after the checksum.
//
// Pure but for load_recording/save_recording, which only read or write the whole file.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "protocol/frame_assembly.hpp"
#include "protocol/messages.hpp"

namespace fogbot::sim {

inline constexpr std::uint16_t kRecordingVersion = 1;
inline constexpr std::size_t kMaxRecordedFrames = 4096;
/// A frame the fragmenter sends whole: at most kMaxFragmentsPerFrame fragments.
inline constexpr std::size_t kMaxRecordedFrameBytes =
    std::size_t{protocol::kMaxFragmentsPerFrame} * protocol::kMaxFragmentDataBytes;

struct RecordedFrame {
  std::uint32_t capture_offset_us = 0;
  std::vector<std::uint8_t> jpeg;
  bool operator==(const RecordedFrame&) const = default;
};

struct FrameRecording {
  std::uint16_t width_px = 640;
  std::uint16_t height_px = 480;
  std::uint32_t frame_period_us = 66'667;
  protocol::CameraInfo camera_info;
  std::vector<RecordedFrame> frames;
  /// Throws std::invalid_argument naming the first bad field (the rules of the format above).
  void validate() const;
  bool operator==(const FrameRecording&) const = default;
};

/// The file's bytes; throws std::invalid_argument when the recording does not validate.
std::vector<std::uint8_t> encode_recording(const FrameRecording& recording);
/// Parses a file's bytes; throws std::invalid_argument("frame recording: " + the reason) when they
/// are not a recording this version reads (bad magic, another version, truncated, a field out of
/// range, a CameraInfo the protocol's decoder refuses, a frame that is not a JPEG, a wrong checksum,
/// bytes after it).
FrameRecording decode_recording(std::span<const std::uint8_t> bytes);

/// decode_recording of the file; throws std::invalid_argument naming the path and the reason.
FrameRecording load_recording(const std::filesystem::path& path);
/// Writes encode_recording's bytes; throws std::runtime_error when the file cannot be written.
void save_recording(const std::filesystem::path& path, const FrameRecording& recording);

}  // namespace fogbot::sim
