// libFuzzer target: the serial link's stream decoder, COBS, the payload unpackers and the controller
// must never crash, read out of bounds or hand out a set-point outside its limits on any byte stream;
// every frame the decoder accepts must survive a rebuild unchanged. Run by tests/protocol/fuzz_run.sh.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "fogbot_link/cobs.h"
#include "fogbot_link/controller.h"
#include "fogbot_link/decoder.h"
#include "fogbot_link/messages.h"

namespace {

void require(bool condition) {
  if (!condition) std::abort();
}

// A frame the decoder accepted, built again and decoded by a fresh decoder, is the same frame.
void check_round_trip(const fogbot_link_frame& frame) {
  std::uint8_t wire[FOGBOT_LINK_MAX_WIRE_BYTES];
  const std::size_t n = fogbot_link_build_frame(frame.type, frame.seq, frame.payload, frame.payload_bytes, wire, sizeof wire);
  require(n > 0);
  fogbot_link_decoder again;
  fogbot_link_decoder_init(&again);
  fogbot_link_frame out{};
  int frames = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (fogbot_link_decoder_push(&again, wire[i], &out) == FOGBOT_LINK_FRAME) {
      ++frames;
      require(out.type == frame.type && out.seq == frame.seq && out.payload_bytes == frame.payload_bytes);
      require(std::memcmp(out.payload, frame.payload, frame.payload_bytes) == 0);
    }
  }
  require(frames == 1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // 1. The bytes as a stream into a decoder: one verdict per delimiter, each accepted frame intact.
  fogbot_link_decoder decoder;
  fogbot_link_decoder_init(&decoder);
  std::uint32_t delimiters = 0, verdicts = 0;
  for (std::size_t i = 0; i < size; ++i) {
    fogbot_link_frame frame{};
    const fogbot_link_verdict v = fogbot_link_decoder_push(&decoder, data[i], &frame);
    if (data[i] == 0) ++delimiters;
    if (v != FOGBOT_LINK_PENDING && v != FOGBOT_LINK_EMPTY) ++verdicts;
    if (v == FOGBOT_LINK_FRAME) {
      check_round_trip(frame);
      fogbot_link_command c;
      fogbot_link_state s;
      fogbot_link_stats t;
      (void)fogbot_link_unpack_command(frame.payload, frame.payload_bytes, &c);
      (void)fogbot_link_unpack_state(frame.payload, frame.payload_bytes, &s);
      (void)fogbot_link_unpack_stats(frame.payload, frame.payload_bytes, &t);
    }
  }
  const fogbot_link_counters& k = decoder.counters;
  require(verdicts <= delimiters);
  require(k.frames + k.crc_errors + k.framing_errors + k.bad_frames == verdicts);
  require(k.bytes == size);

  // 2. COBS alone: whatever decodes re-encodes to something that decodes the same.
  std::uint8_t decoded[512], encoded[600], again[512];
  const long n = fogbot_link_cobs_decode(data, size, decoded, sizeof decoded);
  if (n >= 0) {
    const std::size_t e = fogbot_link_cobs_encode(decoded, static_cast<std::size_t>(n), encoded, sizeof encoded);
    require(e > 0);
    require(fogbot_link_cobs_decode(encoded, e, again, sizeof again) == n);
    require(std::memcmp(decoded, again, static_cast<std::size_t>(n)) == 0);
  }

  // 3. The bytes into a controller, stepped between chunks at times the input picks: the set-point
  //    stays finite and within the limits whatever arrives.
  fogbot_controller_config config;
  fogbot_controller_default_config(&config);
  fogbot_controller controller;
  require(fogbot_controller_init(&controller, &config, 0) == nullptr);
  std::uint32_t now = 0;
  for (std::size_t at = 0; at < size;) {
    const std::size_t chunk = std::min<std::size_t>(size - at, 1 + data[at] % 64);
    fogbot_controller_receive(&controller, data + at, chunk, now);
    now += 1000u * (data[at] % 300u);
    const fogbot_setpoint sp = fogbot_controller_step(&controller, now);
    require(std::isfinite(sp.linear_mps) && std::abs(sp.linear_mps) <= config.max_linear_mps);
    require(std::isfinite(sp.yaw_rate_radps) && std::abs(sp.yaw_rate_radps) <= config.max_yaw_rate_radps);
    require(sp.height_m >= config.min_height_m && sp.height_m <= config.max_height_m);
    require(sp.arm_action <= FOGBOT_LINK_ARM_LAST);
    at += chunk;
  }
  return 0;
}
