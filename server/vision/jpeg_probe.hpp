#pragma once
// Reads a JPEG's frame header without decoding it, so that the pipeline can refuse absurd dimensions
// before OpenCV allocates the image, and refuse truncated streams that libjpeg would "decode" with a
// grey lower half.
#include <cstdint>
#include <optional>
#include <span>

namespace fogbot::server::vision {

struct JpegInfo {
  int width_px = 0;
  int height_px = 0;
  int components = 0;  // 1 grey, 3 colour
};

/// The dimensions from the first SOFn segment of a baseline or progressive JPEG. Nothing when the
/// buffer does not start with SOI, does not end with EOI (trailing zero padding allowed), a segment
/// runs past the end, or the scan starts before any frame header. Reads each byte at most once.
std::optional<JpegInfo> probe_jpeg(std::span<const uint8_t> bytes);

}  // namespace fogbot::server::vision
