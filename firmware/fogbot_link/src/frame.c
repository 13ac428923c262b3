/* Frame building (see frame.h). */
#include "fogbot_link/frame.h"

#include <string.h>

#include "fogbot_link/cobs.h"
#include "fogbot_link/crc32c.h"

size_t fogbot_link_payload_bytes(uint8_t type) {
  switch (type) {
    case FOGBOT_LINK_TYPE_COMMAND: return FOGBOT_LINK_COMMAND_BYTES;
    case FOGBOT_LINK_TYPE_STATE: return FOGBOT_LINK_STATE_BYTES;
    case FOGBOT_LINK_TYPE_STATS: return FOGBOT_LINK_STATS_BYTES;
    default: return 0;
  }
}

size_t fogbot_link_wire_bytes(uint8_t type) {
  const size_t payload = fogbot_link_payload_bytes(type);
  if (payload == 0) return 0;
  /* Under 254 bytes COBS adds exactly one byte; the two delimiters add two. */
  return FOGBOT_LINK_HEADER_BYTES + payload + FOGBOT_LINK_CRC_BYTES + 3u;
}

size_t fogbot_link_build_frame(uint8_t type, uint16_t seq, const uint8_t *payload, size_t n, uint8_t *out,
                               size_t cap) {
  uint8_t frame[FOGBOT_LINK_MAX_FRAME_BYTES];
  const size_t expected = fogbot_link_payload_bytes(type);
  size_t length;
  size_t encoded;
  uint32_t crc;
  if (expected == 0 || n != expected) return 0;
  frame[0] = FOGBOT_LINK_VERSION;
  frame[1] = type;
  frame[2] = (uint8_t)(seq & 0xFFu);
  frame[3] = (uint8_t)(seq >> 8);
  memcpy(frame + FOGBOT_LINK_HEADER_BYTES, payload, n);
  length = FOGBOT_LINK_HEADER_BYTES + n;
  crc = fogbot_link_crc32c(frame, length);
  frame[length++] = (uint8_t)(crc & 0xFFu);
  frame[length++] = (uint8_t)((crc >> 8) & 0xFFu);
  frame[length++] = (uint8_t)((crc >> 16) & 0xFFu);
  frame[length++] = (uint8_t)(crc >> 24);
  if (cap < 2) return 0;
  encoded = fogbot_link_cobs_encode(frame, length, out + 1, cap - 2);
  if (encoded == 0) return 0;
  out[0] = 0;
  out[encoded + 1] = 0;
  return encoded + 2;
}
