#include "server/vision/jpeg_probe.hpp"

#include <cstddef>

namespace fogbot::server::vision {

namespace {

bool is_start_of_frame(uint8_t marker) {
  // SOF0..SOF15 except DHT (C4), JPG (C8) and DAC (CC).
  return marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
}

bool has_no_length(uint8_t marker) {
  // TEM, RST0..RST7, SOI, EOI stand alone.
  return marker == 0x01 || (marker >= 0xD0 && marker <= 0xD9);
}

}  // namespace

std::optional<JpegInfo> probe_jpeg(std::span<const uint8_t> bytes) {
  std::size_t end = bytes.size();
  while (end > 0 && bytes[end - 1] == 0x00) --end;
  if (end < 4 || bytes[0] != 0xFF || bytes[1] != 0xD8 || bytes[end - 2] != 0xFF || bytes[end - 1] != 0xD9) {
    return std::nullopt;
  }
  std::size_t pos = 2;
  while (pos + 1 < end) {
    if (bytes[pos] != 0xFF) return std::nullopt;
    while (pos < end && bytes[pos] == 0xFF) ++pos;  // fill bytes
    if (pos >= end) return std::nullopt;
    const uint8_t marker = bytes[pos++];
    if (has_no_length(marker)) {
      if (marker == 0xD9) return std::nullopt;  // EOI before any frame header
      continue;
    }
    if (marker == 0xDA) return std::nullopt;  // SOS before any frame header
    if (pos + 2 > end) return std::nullopt;
    const std::size_t length = (static_cast<std::size_t>(bytes[pos]) << 8) | bytes[pos + 1];
    if (length < 2 || pos + length > end) return std::nullopt;
    if (is_start_of_frame(marker)) {
      if (length < 8) return std::nullopt;
      JpegInfo info;
      info.height_px = (bytes[pos + 3] << 8) | bytes[pos + 4];
      info.width_px = (bytes[pos + 5] << 8) | bytes[pos + 6];
      info.components = bytes[pos + 7];
      if (info.width_px == 0 || info.height_px == 0 || info.components == 0) return std::nullopt;
      return info;
    }
    pos += length;
  }
  return std::nullopt;
}

}  // namespace fogbot::server::vision
