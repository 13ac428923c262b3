#pragma once
// Helpers for the serial link library's tests: frames as byte vectors, and a decoder that collects
// what it accepts.
#include <cstdint>
#include <vector>

#include "fogbot_link/cobs.h"
#include "fogbot_link/crc32c.h"
#include "fogbot_link/decoder.h"
#include "fogbot_link/messages.h"

namespace fogbot::link_test {

using Bytes = std::vector<std::uint8_t>;

inline void append(Bytes& to, const Bytes& more) { to.insert(to.end(), more.begin(), more.end()); }

inline Bytes encode_command(std::uint16_t seq, const fogbot_link_command& m) {
  Bytes out(FOGBOT_LINK_MAX_WIRE_BYTES);
  out.resize(fogbot_link_encode_command(seq, &m, out.data(), out.size()));
  return out;
}

inline Bytes encode_state(std::uint16_t seq, const fogbot_link_state& m) {
  Bytes out(FOGBOT_LINK_MAX_WIRE_BYTES);
  out.resize(fogbot_link_encode_state(seq, &m, out.data(), out.size()));
  return out;
}

inline Bytes encode_stats(std::uint16_t seq, const fogbot_link_stats& m) {
  Bytes out(FOGBOT_LINK_MAX_WIRE_BYTES);
  out.resize(fogbot_link_encode_stats(seq, &m, out.data(), out.size()));
  return out;
}

/// A state with every field set to something other than zero, all in range.
inline fogbot_link_state valid_state() {
  fogbot_link_state s{};
  s.controller_time_us = 123456789;
  s.linear_mps = 0.125F;
  s.yaw_rate_radps = -0.25F;
  s.height_m = 0.339184F;
  s.lean_rad = 0.01F;
  s.pitch_rad = -0.02F;
  s.odom_x_m = 1.5F;
  s.odom_y_m = -2.5F;
  s.odom_heading_rad = 3.0F;
  s.fell = 0;
  s.box_grasped = 1;
  s.arm_phase = FOGBOT_LINK_PHASE_HOLDING;
  s.command_state = FOGBOT_LINK_COMMAND_FRESH;
  s.command_seq = 0x0102;
  return s;
}

/// Any header and payload with a correct CRC, stuffed and delimited: for frames the builder refuses.
inline Bytes raw_frame(const Bytes& header, const Bytes& payload) {
  Bytes body = header;
  append(body, payload);
  const std::uint32_t crc = fogbot_link_crc32c(body.data(), body.size());
  for (int i = 0; i < 4; ++i) body.push_back(static_cast<std::uint8_t>(crc >> (8 * i)));
  Bytes out(fogbot_link_cobs_max_encoded(body.size()) + 2);
  const std::size_t n = fogbot_link_cobs_encode(body.data(), body.size(), out.data() + 1, out.size() - 2);
  out[0] = 0;
  out[n + 1] = 0;
  out.resize(n + 2);
  return out;
}

/// A frame the decoder accepted, copied out of it.
struct Frame {
  std::uint8_t type = 0;
  std::uint16_t seq = 0;
  Bytes payload;
};

/// A decoder that keeps what it accepted and what it said.
class StreamDecoder {
 public:
  StreamDecoder() { fogbot_link_decoder_init(&decoder_); }
  /// Feeds the bytes; returns the frames accepted on the way.
  std::vector<Frame> feed(const Bytes& bytes) {
    std::vector<Frame> frames;
    for (std::uint8_t b : bytes) {
      fogbot_link_frame f{};
      if (fogbot_link_decoder_push(&decoder_, b, &f) == FOGBOT_LINK_FRAME) {
        frames.push_back(Frame{f.type, f.seq, Bytes(f.payload, f.payload + f.payload_bytes)});
      }
    }
    return frames;
  }
  /// Feeds the bytes; returns every verdict other than PENDING.
  std::vector<fogbot_link_verdict> verdicts(const Bytes& bytes) {
    std::vector<fogbot_link_verdict> out;
    for (std::uint8_t b : bytes) {
      fogbot_link_frame f{};
      const fogbot_link_verdict v = fogbot_link_decoder_push(&decoder_, b, &f);
      if (v != FOGBOT_LINK_PENDING) out.push_back(v);
    }
    return out;
  }
  [[nodiscard]] const fogbot_link_counters& counters() const { return decoder_.counters; }
  /// Every discarded frame, whatever the reason.
  [[nodiscard]] std::uint32_t errors() const {
    return decoder_.counters.crc_errors + decoder_.counters.framing_errors + decoder_.counters.bad_frames;
  }

 private:
  fogbot_link_decoder decoder_{};
};

}  // namespace fogbot::link_test
