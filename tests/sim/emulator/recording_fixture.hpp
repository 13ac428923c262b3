#pragma once
// Recordings for the emulator's tests: frames of given sizes that look like JPEGs (SOI, seeded bytes,
// EOI), so that a byte out of place shows.
#include <cstdint>
#include <initializer_list>
#include <random>

#include "sim/emulator/frame_recording.hpp"

namespace fogbot::sim::testing {

inline FrameRecording synthetic_recording(std::initializer_list<std::size_t> sizes, std::uint32_t seed = 5) {
  FrameRecording rec;
  rec.camera_info.revision = 42;
  std::mt19937 rng(seed);
  std::uint32_t offset = 0;
  for (const std::size_t size : sizes) {
    RecordedFrame f;
    f.capture_offset_us = offset;
    offset += rec.frame_period_us;
    f.jpeg.resize(size);
    for (auto& b : f.jpeg) b = static_cast<std::uint8_t>(rng());
    f.jpeg[0] = 0xFF;
    f.jpeg[1] = 0xD8;
    f.jpeg[size - 2] = 0xFF;
    f.jpeg[size - 1] = 0xD9;
    rec.frames.push_back(std::move(f));
  }
  // The camera as the wire carries it, rounded to binary32: what a decoded recording holds.
  rec.camera_info = decode_recording(encode_recording(rec)).camera_info;
  return rec;
}

}  // namespace fogbot::sim::testing
